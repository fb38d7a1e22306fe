"""Overlap: the core's update on a thread of its own while YADE computes the step's contacts.

A :yref:`PyRunner` first in ``O.engines`` (the launcher), on the engine's own schedule, starts the core's update
with the step, on the positions the engine would read later in the same step; the engine then only collects it:
the same results bit for bit. The launcher is put in from inside a step, and only in a step the loop follows
with another (:mod:`msflow.engine_list`: YADE installs a change of ``O.engines`` made in a step at the start of
the next one, over any change typed at the prompt in between)."""
import os

import numpy as np
from yade import O
from yade.wrapper import PyRunner

from . import _core
from . import engine_list
from . import mpi_link

_CORES = os.cpu_count() or 1


class Overlap(object):
    """The launcher of one engine (found by its key) and what the overlap has done so far."""

    def __init__(self, key):
        self.key = key
        self.runner = None
        self.launchedAt = None    # O.iter of the step whose update the launcher started
        self.positionsSet = False  # an engine moved walls in a step: overlap is off for good
        self.overlapped = 0        # updates that ran in the background

    def wanted(self, eng):
        """Overlap pays only for the per-sphere modes, and only on a core that YADE's threads leave free."""
        return eng.overlap and eng._mode in ("coupled", "undrained") and not self.positionsSet and _CORES > _core.threads() \
            and not mpi_link.active()  # (the workers serve the update in the engine's own place in the step)

    def due(self, eng):
        """Whether *eng* runs in this step and its update can start now, in the background."""
        return not (eng._pending is not None or eng._core is None or not self.wanted(eng) or eng.dead
                    or eng.iterPeriod <= 0 or O.iter - eng.iterLast < eng.iterPeriod or 0 <= eng.nDo <= eng.nDone
                    or not any(e is eng for e in O.engines))  # (after O.load: an engine of the scene before)

    def launch(self, eng):
        """At the start of a DEM step in which *eng* will run: start the core's update in the background."""
        if self.due(eng):
            eng._begin(background=True)
            self.launchedAt = O.iter

    def keep(self, eng):
        """Keep the launcher first in O.engines, on the engine's schedule (dead while overlap does not pay)."""
        launcher = self.runner
        if not self.wanted(eng):
            if launcher is not None:
                launcher.dead = True
            return
        if launcher is None or not any(e is launcher for e in O.engines):
            command = f"__import__('msflow.engine', fromlist=['_launch'])._launch('{self.key}')"
            engines = list(O.engines)
            launcher = next((e for e in engines if isinstance(e, PyRunner) and e.command == command), None)
            if launcher is None:  # not there after an O.load either: put one first (from the next step on)
                # nDone 1: a PeriodicEngine that never ran takes its first check as its start, a step late
                launcher = PyRunner(command=command, iterPeriod=eng.iterPeriod, nDone=1)
                if not engine_list.replace([launcher] + engines):
                    return  # this update runs in step; a later one puts the launcher in
            self.runner = launcher
        launcher.dead = False
        launcher.iterPeriod, launcher.iterLast = eng.iterPeriod, eng.iterLast

    def checkWallsStill(self, bodies, wallPos):
        """The update read the walls at the start of the step: stop overlapping if an engine moved them since."""
        now = bodies.wallPositionsOnly()
        if now.shape == wallPos.shape and np.array_equal(now, wallPos):
            return
        self.positionsSet = True
        moved = int(np.argmax(np.abs(now - wallPos).max(axis=1))) if now.shape == wallPos.shape else 0
        print(f"MeasurementSphereFlowEngine: wall {int(bodies.coreWallIds()[moved])} moved between the start of "
              "the step and this engine (an engine sets positions itself): this update used the positions at the "
              "start of the step; overlap is off from now on", flush=True)


def coreThreads(threads, every, background):
    """The core's threads: *threads* if set; by default one in the background (YADE has the other core), else a
    second thread only when updates come at most 5 steps apart (measured: it saves 15% of the core's time at
    every = 1; 20 steps apart, waking the idle thread costs more than it saves)."""
    if threads or background:
        return threads or 1
    return 0 if every is not None and every <= 5 else 1
