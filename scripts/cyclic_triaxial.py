"""Stress-controlled cyclic undrained triaxial test: cycles to liquefaction at a cyclic stress ratio.

    yade -n -x scripts/cyclic_triaxial.py [--state loose|medium|dense] [--csr 0.2] [--frequency 5]
                                          [--cell cylinder|box] [--seed N] [--specimen FILE] [--max-cycles 100]
                                          [--mode coupled|...] [--out DIR] [--quick]

Without ``-x`` YADE's prompt follows the run (``run``, ``fluid``, ``plot.plot()``), as with the monotonic
scripts. Options: ``--help``; what it does and writes: :mod:`msflow.cyclic`.
"""
from yade import plot  # for the prompt: plot.plot() draws the run's live curves

from msflow import cyclic

run = cyclic.main()
