"""MeasurementSphereFlowEngine: the msflow core as an engine in YADE's ``O.engines``.

The engine is a Python subclass of YADE's :yref:`PyRunner` (so it keeps its identity, ``label`` and
attributes in ``O.engines``). Every ``chosenEvery`` DEM steps it gathers the ball and wall positions in bulk,
advances the fluid over the time since its last update, and sets the pore forces as YADE permanent forces,
which act at every step until the next update. Place it after the InteractionLoop and before
NewtonIntegrator (and, with a TriaxialStressController, anywhere: permanent forces are seen by it).

It coordinates parts that each do one job: the attributes (:mod:`msflow.engine_runner`), the scene's bodies
(:mod:`msflow.scene_bodies`), the core (:mod:`msflow.core`), ``auto``'s choice (:mod:`msflow.mode_choice`), the
lumped model (:mod:`msflow.lumped`), the checks (:mod:`msflow.engine_checks`), the overlap
(:mod:`msflow.overlap`), the queries (:mod:`msflow.engine_queries`), persistence (:mod:`msflow.engine_state`)
and the exchange with yade.mpy's workers (:mod:`msflow.mpi_link`, :mod:`msflow.mpi_bodies`, and for their own
update :mod:`msflow.mpi_update`, :mod:`msflow.mpi_fluid`).
"""
import time
import uuid
import warnings

import numpy as np
from yade import O
from yade.wrapper import NewtonIntegrator

from . import divergence
from . import engine_attributes as spec
from . import engine_state
from . import mpi_link
from . import mpi_update
from . import relative_drag
from . import runners
from .core import FluidCore
from .engine_checks import EngineChecks
from .engine_queries import EngineQueries
from .engine_runner import AttributedRunner
from .lumped import LumpedCell
from .mode_choice import ModeChoice
from .overlap import Overlap, coreThreads
from .mpi_bodies import MasterBodies
from .scene_bodies import SceneBodies


def _run(key):
    """Entry point of the PyRunner command: the live engine, or one restored from the scene (after O.load, or
    O.loadTmp: the engine in O.engines is then a plain PyRunner, whatever msflow.runners still holds). Under
    yade.mpy the master's engine updates the fluid and the workers serve it (msflow.mpi_link)."""
    split = mpi_link.active()
    if split:
        mpi_link.splitReady()
    if split and mpi_link.rank() > 0:
        mpi_link.serve(key)
        return
    eng = runners.get(key) if runners.registered(key) else None
    if eng is None or not any(e is eng for e in O.engines):
        eng = engine_state.restored(MeasurementSphereFlowEngine, key)
    _reporting(eng, eng._splitStep if split else eng._fluidStep)


def _launch(key):
    """Entry point of the PyRunner that starts an overlapped update at the beginning of a DEM step."""
    eng = runners.get(key) if runners.registered(key) else None
    if eng is not None:  # after O.load the engine is restored by its own first call, which runs in step
        _reporting(eng, lambda: eng._overlap.launch(eng))


def _reporting(eng, action):
    eng.__dict__["_lastError"] = None
    try:
        action()
    except Exception as err:  # YADE reports it as 'PyRunner error.': keep what it was
        eng.__dict__["_lastError"] = err
        raise


class MeasurementSphereFlowEngine(EngineQueries, AttributedRunner):
    __doc__ = spec.docstring(
        "Pore fluid by the measurement-sphere method: every ball has a measurement sphere of radius "
        "about sphereFactor x its radius (see sphereRadius); its strain is fitted to the motion of the balls and "
        "walls that cut it, its volumetric strain changes its pore pressure, Darcy's law exchanges fluid between "
        "neighbouring spheres, and the pressures push on balls and walls. Pressures are excess pore pressures [Pa], "
        "compression positive. Under yade.mpy (mp.mpirun) the master's engine updates the fluid on the workers' "
        "balls and the workers hold their balls' pore forces (msflow.mpi_link), or, with mpiFluid='workers', each "
        "worker updates its own balls' spheres (msflow.mpi_update): query it on the master."
        "\n\nMethods: pressure(id), pressures(), meanPressure(), wallForce(id), "
        "volumetricStrain(id), setPressures(values), diagnostics(), criticalStep(), saveScene(path).")

    def __init__(self, **kwargs):
        key = kwargs.pop("_key", None) or uuid.uuid4().hex
        AttributedRunner.__init__(self, kwargs, command=f"__import__('msflow.engine', fromlist=['_run'])._run('{key}')",
                                  iterPeriod=1, initRun=True)
        self.__dict__.update(_key=key, _core=None, _bodies=None, _lastTime=None, _mode=None, _every=None, _updates=0,
                             _lumped=LumpedCell(), _choice=ModeChoice(), _checks=EngineChecks(), _overlap=Overlap(key),
                             _ballForces=None, _wallForces=None, _pendingState=None, _pending=None,
                             _link=mpi_link.MasterLink(), _workersUpdate=mpi_update.WorkersUpdate(), _wallSpec=None,
                             _timers=dict.fromkeys(("gather", "core", "scatter"), 0.0))
        runners.register(self, key)  # (its command names the key: msflow.runners keeps it while the scene runs it)

    chosenMode = property(lambda self: self._mode)
    chosenEvery = property(lambda self: self._every)
    drainageNumber = property(lambda self: self._choice.drainage)
    updates = property(lambda self: self._updates)
    lastError = property(lambda self: self.__dict__.get("_lastError"))
    mpiCheck = property(lambda self: dict(self._workersUpdate.check))

    def _log(self, text):
        if self.verbose:
            print(text, flush=True)

    # -- the scene and the core ---------------------------------------------------------------------------
    def _build(self):
        """Scan the scene and make the core; keeps pressures of balls that survive a rescan."""
        old = None
        if self._core is not None and self._bodies is not None:
            ids = self._bodies.ballIds.tolist()
            old = (dict(zip(ids, self._core.pressures().tolist())), dict(zip(ids, self._core.vapour().tolist())))
        first = self._bodies is None
        warn = self._log if first else None
        split = mpi_link.active()
        moved = None  # the balls moved to yade.mpy's workers, or back: the same balls keep their whole fluid state
        if not first and self._core is not None and split != isinstance(self._bodies, MasterBodies):
            moved = (self._bodies.ballIds, engine_state.encode(self))
        bodies = MasterBodies(self._link, self.ballIds, self.wallIds, warn) if split else \
            SceneBodies(self.ballIds, self.wallIds, warn)
        if moved is not None and np.array_equal(moved[0], bodies.ballIds):
            self.__dict__["_pendingState"] = moved[1]
        drained = set(self.drainedWalls)
        unknown = drained - set(bodies.wallIds.tolist())
        if unknown:
            raise ValueError(f"drainedWalls: {sorted(unknown)} are not walls the engine sees")
        mode = self.mode if self.mode != "auto" else (self._mode or "coupled")
        core = FluidCore(**{name: getattr(self, name) for name in spec.CORE_SHARED}, darcy=(mode != "undrained"),
                         wallImages=self._wallImages(bodies),
                         minimumPressure=spec.minimumPressure(self.cavitationPressure, self.backPressure))
        balls, wallPos = bodies.gather()
        core.setBalls(balls, bodies.radii)
        coreIds = bodies.coreWallIds()
        walls = dict(planes=(wallPos[:len(bodies.planeIndex)], bodies.planeNormals), facets=bodies.facetVertices,
                     facetPositions=wallPos[len(bodies.planeIndex):], drained=[int(i) in drained for i in coreIds],
                     drainedPressures=[self.drainedPressure] * len(coreIds))
        core.setWalls(**walls)
        if old:
            core.setPressures([old[0].get(int(i), 0.0) for i in bodies.ballIds])
            core.setVapour([old[1].get(int(i), 0.0) for i in bodies.ballIds])
        self.__dict__.update(_core=core, _bodies=bodies, _mode=mode, _stale=False, _judged=None, _newton=None,
                             _wallSpec=walls)
        self._workersUpdate.reset()
        self._checks.rebuilt()
        self._choice.scanned(core, self._interior(balls, wallPos), wallPos)
        contacts = bodies.contactsPerBall() if first else None
        if contacts is not None and contacts < divergence.MIN_CONTACTS:
            # A cloud's measurement spheres read balls flying past each other as strain: say so, at once.
            warnings.warn("MeasurementSphereFlowEngine: " + divergence.not_a_packing(contacts), RuntimeWarning)
        if self._pendingState is not None:
            engine_state.apply(self, self._pendingState)
            self.__dict__["_pendingState"] = None

    def _gather(self):
        """Ball and wall positions; the gather itself tells when bodies were erased or appended."""
        gathered = self._bodies.gather()
        if gathered is None:
            self._rescan()
            gathered = self._bodies.gather()
        return gathered

    def _rescan(self):
        self._log("MeasurementSphereFlowEngine: bodies were erased or appended: rescanning the scene")
        self._build()

    # -- what the engine reads of the scene ---------------------------------------------------------------
    def _fluidStiffness(self, porosity=None):
        """M [Pa], the fluid's stiffness against bulk strain: Ew, or Ew / n with the porosity law (n the cell's
        porosity if known, else 0.4: a sphere's pressure follows its own porosity, of that order)."""
        if self.pressureLaw != "porosity":
            return self.fluidModulus
        return self.fluidModulus / (porosity if porosity else 0.4)

    def _cellStiffness(self, volume):
        """M [Pa] of the cell of *volume* [m3]: the lumped pressure's stiffness against the cell's strain."""
        return self._fluidStiffness(self._checks.cellPorosity(self, volume))

    def _wallImages(self, bodies=None):
        """Whether the core fits with wall images: the attribute, or with None on for graded balls (*bodies*, the
        scanned scene's by default) and below divergence.MIN_DAMPING (doc/method.md sections 9 and 10)."""
        if self.wallImages is not None:
            return self.wallImages
        bodies = bodies if bodies is not None else self._bodies
        return bool(bodies is not None and bodies.graded) or self._damping() < divergence.MIN_DAMPING

    def _damping(self):
        """The local damping of the scene's NewtonIntegrator (0 if there is none), looked up once per (re)build."""
        newton = self.__dict__.get("_newton")
        if newton is None:
            newton = self.__dict__["_newton"] = next((e for e in O.engines if isinstance(e, NewtonIntegrator)), False)
        return float(newton.damping) if newton else 0.0

    # -- the fluid update -------------------------------------------------------------------------------
    def _fluidStep(self):
        if self._pending is not None:
            self._complete()
        if self._overlap.launchedAt == O.iter:  # this step's update was started with the step and is now complete
            return
        self._begin(background=False)
        self._complete()

    def _splitStep(self):
        """The update under yade.mpy: the workers serve it from its start to its end, failed or not. With mpiFluid
        other than 'master' they take the update over after the master's first (msflow.mpi_update)."""
        link = self._link
        link.begin()
        try:
            mpi_link.refuseReallocation()
            if self.mpiFluid != "master" and self.relativeDrag:
                raise ValueError("relativeDrag: not with mpiFluid 'workers' or 'check' (the master's update only)")
            workers = self._workersUpdate
            if workers.takes(self):
                workers.step(self)
            else:
                self._fluidStep()
                if self.mpiFluid != "master" and not workers.widened and isinstance(self._bodies, MasterBodies):
                    workers.widen(self)
        except BaseException as err:
            link.finish(self.iterPeriod, err)
            raise
        link.finish(self.iterPeriod)

    def _begin(self, background):
        """Everything up to the core's update, which runs in the background (see overlap) or here."""
        if self._core is None or self.__dict__.get("_stale"):
            self._build()
        elif self._mode == "lumped" and self._bodies.changed():
            self._rescan()
        if self._every is None or self.__dict__.get("_judged") != (O.dt, self._damping()):
            self._checks.judge(self)
        now = O.time
        dt = 0.0 if self._lastTime is None else now - self._lastTime
        self.__dict__["_lastTime"] = now
        t0 = time.perf_counter()
        lumped = self._mode == "lumped"  # one pressure: the walls are all it needs to read
        balls, wallPos = (None, self._bodies.wallPositionsOnly()) if lumped else self._gather()
        if self.mode == "auto":
            choice, why = self._choice.judge(self, self._mode, balls, wallPos, dt)
            if choice != self._mode:
                self._log(f"MeasurementSphereFlowEngine (auto): {choice} ({why})")
                self._switch(choice, balls, wallPos)
            if balls is None and self._mode != "lumped":
                balls, wallPos = self._gather()
        t1 = time.perf_counter()
        pending = dict(balls=balls, wallPos=wallPos, gather=t1 - t0, forces=None, background=False, dt=dt)
        if self._mode == "lumped":
            pending["forces"] = (None, self._lumped.wallForces(self._core, wallPos, self._interior(balls, wallPos),
                                                               self._cellStiffness, floor=self._core.minimumPressure))
        else:
            pending["background"] = background and self._overlap.wanted(self)
            self._core.threads = coreThreads(self.threads, self._every, pending["background"])
            (self._core.startStep if pending["background"] else self._core.step)(balls, dt, wallPos)
        pending["core"] = time.perf_counter() - t1
        self.__dict__["_pending"] = pending

    def _complete(self):
        """Collect the update begun by _begin (waiting for the core if it ran in the background) and set the forces."""
        pending = self._pending
        self.__dict__["_pending"] = None
        t1 = time.perf_counter()
        if pending["forces"] is None:
            ballForces, wallForces = self._core.ballForces(), self._core.wallForces()  # waits for the core
        else:
            ballForces, wallForces = pending["forces"]
        if not self._checks.stepMeasured and self._mode != "lumped":
            self._checks.timeStep(self)  # the first update's core can measure the fluid's stiffness: check O.dt again
        if pending["background"]:
            self._overlap.checkWallsStill(self._bodies, pending["wallPos"])
        self._checks.bounded(self, pending["balls"], pending["wallPos"])
        if ballForces is not None and self.relativeDrag:
            ballForces = ballForces + self._drag(pending["dt"])
        t2 = time.perf_counter()
        self._scatter(ballForces, wallForces)
        timers = self._timers
        timers["gather"] += pending["gather"]
        timers["core"] += pending["core"] + t2 - t1
        timers["scatter"] += time.perf_counter() - t2
        self.__dict__["_updates"] = self._updates + 1
        self._overlap.overlapped += pending["background"]
        if not pending["background"]:  # the launcher started this update, so it is in place and on time
            self._overlap.keep(self)

    def _drag(self, measured):
        """Darcy's drag on the balls' motion relative to their neighbours over the last *measured* seconds, held
        until the next update (relativeDrag; msflow.relative_drag)."""
        k = self.permeability if self.dragPermeability is None else self.dragPermeability
        core = self._core
        beta = relative_drag.coefficient(self._bodies.radii, core.solidFractions(), k, self.fluidDensity,
                                         self.gravity) if k > 0 else None
        displacement, reach = core.relativeMotion()
        return relative_drag.forces(displacement, reach, measured, self._every * O.dt, self._bodies.masses, beta)

    def _switch(self, mode, balls, wallPos):
        """Change mode keeping the fluid state: a lumped pressure spreads to every sphere, and back."""
        if self._mode == "lumped" and self._lumped.pressure is not None:
            self._core.setPressures(np.full(self._core.ballCount(), self._lumped.pressure))
            self._core.setVapour(np.full(self._core.ballCount(), self._lumped.vapour))
        previous = self._mode
        self.__dict__["_mode"] = mode
        if mode == "lumped":
            spread = self._core.ballCount() and previous is not None
            u = float(np.mean(self._core.pressures())) if spread else 0.0
            self._lumped.state = None
            self._lumped.wallForces(self._core, wallPos, self._interior(balls, wallPos), self._cellStiffness, initial=u)
            self._lumped.set(u, float(np.mean(self._core.vapour())) if spread else 0.0)
        else:
            pressures, vapour = self._core.pressures(), self._core.vapour()
            self._build()
            self._core.setPressures(pressures)
            self._core.setVapour(vapour)

    @staticmethod
    def _interior(balls, wallPos):
        """A point inside the cell: the balls' centroid, or the walls' (inside a convex cell too)."""
        points = balls if balls is not None and len(balls) else wallPos
        # a product: a third of mean(axis=0)'s time, and a tenth of it as the first numpy call after a DEM step
        return np.full(len(points), 1.0 / len(points)) @ points

    def _scatter(self, ballForces, wallForces):
        """Pore forces as permanent forces: they act at every DEM step until the next update."""
        bodies = self._bodies
        if ballForces is not None:
            bodies.ballForces.set(ballForces)
        elif self._ballForces is not None:  # coming from a per-ball mode: clear the balls' old forces
            bodies.ballForces.clear()
        bodies.wallForces.set(wallForces)
        self.__dict__.update(_ballForces=ballForces, _wallForces=wallForces)
