"""How msflow's scripts split a box under :mod:`yade.mpy`: the balls in slabs along x, one per worker, the walls
to the master, and mpy's settings that the engine needs (scripts/mpi_box.py, scripts/triaxial_mpi.py)."""
import sys
import traceback

import numpy as np


def slabs(balls, workers):
    """The subdomain (1..*workers*) of each ball of *balls*: its slab in x, the slabs holding equal counts."""
    x = [b.state.pos[0] for b in balls]
    return 1 + np.searchsorted(np.quantile(x, np.arange(1, workers) / workers), x)


def ready(workers, balls, reallocate=0):
    """The balls in slabs for *workers* workers and mpy set for the engine (forces summed on the master's walls,
    no migration between workers unless *reallocate*, which the engine refuses); returns the mpy module. A serial
    NewtonIntegrator moves only subdomain 0's bodies: call this just before the split."""
    from yade import mpy as mp
    for b, s in zip(balls, slabs(balls, workers)):
        b.subdomain = int(s)
    mp.REALLOCATE_FREQUENCY = reallocate
    mp.ACCUMULATE_FORCES = True
    mp.VERBOSE_OUTPUT = False
    mp.YADE_TIMING = False
    return mp


def abortAll(mp):
    """The master's end of a failed split run: its error printed, every process stopped (MPI_Abort). The ranks
    stop the step with the same error (msflow.mpi_link), but what YADE 2023.02a's mpy then does with spawned
    workers that raised is left to Open MPI's finalisation, which now and then hung the script for minutes
    (a test's run, once in several under load)."""
    traceback.print_exc()
    sys.stdout.flush()
    sys.stderr.flush()
    mp.comm.Abort(1)
