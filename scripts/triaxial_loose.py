"""Undrained triaxial test on the reference paper's loose specimen (e0 target 1.03, 20 kPa).

    yade -n -x scripts/triaxial_loose.py [--out DIR] [--seed N] [--cell cylinder|box] [--mode coupled|...]

Options: ``yade -n -x scripts/triaxial_loose.py --help``; what it does and writes: :mod:`msflow.triaxial`.
"""
import sys

from msflow import triaxial

triaxial.main('loose')
sys.exit(0)
