"""Undrained triaxial test on the reference paper's loose specimen (e0 target 1.03, 20 kPa).

    yade -n -x scripts/triaxial_loose.py [--out DIR] [--seed N] [--cell cylinder|box] [--mode coupled|...]
    yade scripts/triaxial_loose.py [--interactive] ...

Without ``-x`` YADE's prompt follows the run, the scene alive: the engine is ``fluid`` (its label), the test
``run`` (``run.history``, ``run.cell``, ``run.summary``) and ``plot.plot()`` draws the live curves. With
``--interactive`` the scene is left paused before the shear; ``O.run()`` runs it.

Options: ``yade -n -x scripts/triaxial_loose.py --help``; what it does and writes: :mod:`msflow.triaxial`.
"""
from yade import plot  # for the prompt: plot.plot() draws the run's live curves

from msflow import triaxial

run = triaxial.main('loose')
