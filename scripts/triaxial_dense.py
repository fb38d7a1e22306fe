"""Undrained triaxial test on the reference paper's dense specimen (e0 target 0.80, 20 kPa).

    yade -n -x scripts/triaxial_dense.py [--out DIR] [--seed N] [--cell cylinder|box] [--mode coupled|...]

Options: ``yade -n -x scripts/triaxial_dense.py --help``; what it does and writes: :mod:`msflow.triaxial`.
"""
import sys

from msflow import triaxial

triaxial.main('dense')
sys.exit(0)
