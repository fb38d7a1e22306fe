"""MeasurementSphereFlowEngine: the msflow core as an engine in YADE's ``O.engines``.

The engine is a Python subclass of YADE's :yref:`PyRunner` (so it keeps its identity, ``label`` and
attributes in ``O.engines``). Every ``chosenEvery`` DEM steps it gathers the ball and wall positions in bulk,
advances the fluid over the time since its last update, and sets the pore forces as YADE permanent forces,
which act at every step until the next update. Place it after the InteractionLoop and before
NewtonIntegrator (and, with a TriaxialStressController, anywhere: permanent forces are seen by it).
"""
import ast
import base64
import io
import math
import os
import time
import uuid
import warnings
import weakref

import numpy as np
from yade import O
from yade.wrapper import NewtonIntegrator, PyRunner

from . import engine_attributes as spec
from . import _core
from .core import FluidCore
from . import divergence
from . import engine_list
from . import fluid_stiffness
from .drainage import drainageNumber, pickMode
from .scene_bodies import SceneBodies, contactsPerBall
from .servo_check import check as checkServo

_engines = weakref.WeakValueDictionary()
_TAG = "msflow:"
_CORES = os.cpu_count() or 1


#: Engines restored after O.load whose place in O.engines is still their plain PyRunner (engine_list: the
#: list can change only in a step the loop follows with another), with that PyRunner.
_unplaced = {}


def _run(key):
    """Entry point of the PyRunner command: the live engine, or one restored from the scene (after O.load)."""
    eng = _engines.get(key)
    if eng is None or not any(e is eng for e in O.engines):
        eng = _restored(key)
    _reporting(eng, eng._fluidStep)


def _launch(key):
    """Entry point of the PyRunner that starts an overlapped update at the beginning of a DEM step."""
    eng = _engines.get(key)
    if eng is not None:  # after O.load the engine is restored by its own first call, which runs in step
        _reporting(eng, eng._launch)


def _reporting(eng, action):
    eng.__dict__["_lastError"] = None
    try:
        action()
    except Exception as err:  # YADE reports it as 'PyRunner error.': keep what it was
        eng.__dict__["_lastError"] = err
        raise


def _restored(key):
    """After O.load the engine comes back as a plain PyRunner: rebuild it and its state from O.tags (once per
    load), and put it in the PyRunner's place in O.engines as soon as the list may change."""
    engines = list(O.engines)
    k = next((k for k, e in enumerate(engines) if isinstance(e, PyRunner) and f"_run('{key}')" in e.command), None)
    if k is None:
        raise RuntimeError(f"MeasurementSphereFlowEngine: no engine with key {key} in O.engines")
    runner = engines[k]
    token, eng = _unplaced.get(key, (None, None))
    if token is None or token not in runner.command:  # not restored from this scene yet
        state = O.tags[_TAG + key] if (_TAG + key) in O.tags.keys() else None
        if state is None:
            raise RuntimeError("MeasurementSphereFlowEngine: its state is not in the scene; save scenes with "
                               "engine.saveScene(path) (O.save alone keeps no Python state)")
        eng = MeasurementSphereFlowEngine._fromState(key, runner, state)
        # YADE hands out a new Python wrapper of a C++ PyRunner at each read: the mark in its command is what
        # tells this scene's runner from a reloaded one
        token = f"  # restored {uuid.uuid4().hex}"
        runner.command += token
        _unplaced[key] = (token, eng)
    eng.iterLast, eng.nDone = runner.iterLast, runner.nDone  # YADE schedules the runner until eng takes its place
    engines[k] = eng
    if engine_list.replace(engines):
        del _unplaced[key]
    return eng


class MeasurementSphereFlowEngine(PyRunner):
    __doc__ = spec.docstring(
        "Pore fluid by the measurement-sphere method: every ball has a measurement sphere of radius "
        "about sphereFactor x its radius (see sphereRadius); its strain is fitted to the motion of the balls and "
        "walls that cut it, its volumetric strain changes its pore pressure, Darcy's law exchanges fluid between "
        "neighbouring spheres, and the pressures push on balls and walls. Pressures are excess pore pressures [Pa], "
        "compression positive.\n\nMethods: pressure(id), pressures(), meanPressure(), wallForce(id), "
        "volumetricStrain(id), setPressures(values), diagnostics(), criticalStep(), saveScene(path).")

    def __init__(self, **kwargs):
        values = {name: (list(d[0]) if isinstance(d[0], list) else d[0]) for name, d in spec.ATTRIBUTES.items()}
        for name in list(kwargs):
            if name in spec.ATTRIBUTES:
                values[name] = spec.ATTRIBUTES[name][2](name, kwargs.pop(name))
        key = kwargs.pop("_key", None) or uuid.uuid4().hex
        PyRunner.__init__(self, command=f"__import__('msflow.engine', fromlist=['_run'])._run('{key}')",
                          iterPeriod=1, initRun=True, **kwargs)
        self.__dict__.update(_values=values, _key=key, _core=None, _bodies=None, _lastTime=None, _mode=None,
                             _every=None, _drainage=float("nan"), _updates=0, _lumped=None, _ballForces=None,
                             _wallForces=None, _pendingState=None, _pending=None, _launchedAt=None,
                             _launcher=None, _timers=dict.fromkeys(("gather", "core", "scatter"), 0.0))
        _engines[key] = self

    # -- attributes ---------------------------------------------------------------------------------------
    def __getattr__(self, name):
        values = self.__dict__.get("_values")
        if values is not None and name in values:
            return values[name]
        raise AttributeError(name)

    def __setattr__(self, name, value):
        if name in spec.ATTRIBUTES:
            self._values[name] = spec.ATTRIBUTES[name][2](name, value)
            if name not in ("verbose", "lumpedBelow", "undrainedAbove", "every", "servoLimit", "threads", "overlap"):
                self.__dict__["_stale"] = True  # rebuilt at the next update, keeping the pressures
            if name == "every":
                self.__dict__["_every"] = None
        else:
            PyRunner.__setattr__(self, name, value)

    @property
    def chosenMode(self):
        return self._mode

    @property
    def chosenEvery(self):
        return self._every

    @property
    def drainageNumber(self):
        return self._drainage

    @property
    def updates(self):
        return self._updates

    @property
    def lastError(self):
        return self.__dict__.get("_lastError")

    # -- set-up ---------------------------------------------------------------------------------------------
    def _log(self, text):
        if self.verbose:
            print(text, flush=True)

    def _build(self):
        """Scan the scene and make the core; keeps pressures of balls that survive a rescan."""
        old = None
        if self._core is not None and self._bodies is not None:
            old = dict(zip(self._bodies.ballIds.tolist(), self._core.pressures().tolist()))
        bodies = SceneBodies(self.ballIds, self.wallIds, warn=self._log if self._bodies is None else None)
        drained = set(self.drainedWalls)
        unknown = drained - set(bodies.wallIds.tolist())
        if unknown:
            raise ValueError(f"drainedWalls: {sorted(unknown)} are not walls the engine sees")
        mode = self.mode if self.mode != "auto" else (self._mode or "coupled")
        core = FluidCore(fluidModulus=self.fluidModulus, permeability=self.permeability, fluidDensity=self.fluidDensity,
                         gravity=self.gravity, sphereFactor=self.sphereFactor, sphereRadius=self.sphereRadius,
                         darcy=(mode != "undrained"),
                         substepping=self.substepping, networkCorrection=self.networkCorrection,
                         wallImages=self._wallImages(), cellVolumeConstraint=self.cellVolumeConstraint,
                         forceModel=self.forceModel, pressureLaw=self.pressureLaw)
        balls, wallPos = bodies.gather()
        core.setBalls(balls, bodies.radii)
        coreIds = bodies.coreWallIds()
        planes = (wallPos[:len(bodies.planeIndex)], bodies.planeNormals)
        core.setWalls(planes=planes, facets=bodies.facetVertices, facetPositions=wallPos[len(bodies.planeIndex):],
                      drained=[int(i) in drained for i in coreIds], drainedPressures=[self.drainedPressure] * len(coreIds))
        if old:
            core.setPressures([old.get(int(i), 0.0) for i in bodies.ballIds])
        first = self._bodies is None
        rho = core.sphereRadii()  # fixed until the next rebuild: auto's grain scale reads it at every judgement
        self.__dict__.update(_core=core, _bodies=bodies, _mode=mode, _stale=False, _judged=None,
                             _newton=None, _bound=None, _preparedStress=None, _stepMeasured=False,
                             _fluidEigenvalue=None,
                             _meanSphereRadius=float(np.mean(rho)) if len(rho) else 0.0)
        contacts = self._contactsPerBall() if first else None
        if contacts is not None and contacts < divergence.MIN_CONTACTS:
            # A cloud's measurement spheres read balls flying past each other as strain: say so, at once.
            warnings.warn("MeasurementSphereFlowEngine: " + divergence.not_a_packing(contacts), RuntimeWarning)
        if self._pendingState is not None:
            self._applyState(self._pendingState)
            self.__dict__["_pendingState"] = None

    def _judgement(self):
        """What the fluid's springs are judged against besides the engine's attributes (whose change rebuilds it)."""
        return (O.dt, self._damping())

    def _judgeStiffness(self):
        """The fluid as a spring against the DEM (msflow.fluid_stiffness): at the first update after a (re)build and
        whenever O.dt or the damping changes, check O.dt and the walls' servos, then choose the interval. Until the
        checks pass they run at every update: a stopped run stops again."""
        self._checkTimeStep()
        self._checkServo()
        images = self._wallImages()
        if self._core is not None and bool(self._core.wallImages) != images:
            self._core.wallImages = images
            self._log(f"MeasurementSphereFlowEngine: wall images {'on' if images else 'off'} (NewtonIntegrator's "
                      f"damping {self._damping():g})")
        if (self.forceModel == "consistent" and not images and self._damping() < divergence.MIN_DAMPING
                and self._mode != "lumped"):
            self._log(f"MeasurementSphereFlowEngine: NewtonIntegrator's damping {self._damping():g} is below "
                      f"{divergence.MIN_DAMPING:g}: the seepage force's one-sided fits at the walls can feed the balls "
                      "energy that nothing takes away; wallImages=True fits them two-sided (doc/method.md section 10); "
                      "the run stops if its pressures diverge")
        every = self._chooseEvery()
        if self._every is not None and every != self._every:
            self._log(f"MeasurementSphereFlowEngine: every {self._every} -> {every} (O.dt {O.dt:.3g} s, damping "
                      f"{self._damping():g})")
        self.__dict__.update(_every=every, _judged=self._judgement())
        self.iterPeriod = every

    def _checkTimeStep(self):
        """Stop before a leapfrog step that the contacts and the fluid's spring together make unstable. Before the
        core's first update each ball's own spring is all there is to go on; from then on the fluid's stiffness
        is measured on the core's linearised update (its largest eigenvalue: collective motions of neighbours load
        the fluid several times more than one ball does, msflow.fluid_stiffness), at each judgement and once
        right after the first update."""
        masses, contacts = self._bodies.masses, self._bodies.contactStiffness()
        measured = self._core is not None and self._mode != "lumped" and self._core.diagnostics()["updates"] > 0
        if measured:
            lam = fluid_stiffness.largestEigenvalue(self._core.fluidStiffnessProduct, masses)
            crit = fluid_stiffness.coupledCriticalStep(masses, contacts, lam)
            spring = (f"the fluid's stiffness, measured on its update, has a largest eigenvalue of {lam:.3g} 1/s2 over "
                      f"the ball masses")
        else:
            crit = fluid_stiffness.criticalStep(masses, contacts, self._ballStiffness())
            spring = f"the fluid is a spring of up to {float(np.max(self._ballStiffness(), initial=0)):.3g} N/m on a ball"
        # (measured only once passed: a run stopped here stops again at its next update)
        self.__dict__.update(_stableDt=crit, _stepMeasured=measured and O.dt <= crit,
                             _fluidEigenvalue=lam if measured else None)
        if O.dt > crit:
            raise RuntimeError(
                f"MeasurementSphereFlowEngine: O.dt = {O.dt:.3g} s exceeds {crit:.3g} s, the critical step of the balls' "
                f"contacts and the pore fluid together ({spring}: msflow.fluid_stiffness). Set "
                f"O.dt below {crit:.3g} s (YADE's usual margin: {0.5 * crit:.3g} s), or lower fluidModulus.")

    def _chooseEvery(self):
        """The interval asked for, or the one that keeps the held pore forces stable (msflow.fluid_stiffness)."""
        safe = fluid_stiffness.stableEvery(self._bodies.masses, self._ballStiffness(), O.dt, self._damping())
        self.__dict__["_stableEvery"] = safe
        return self.every if self.every > 0 else safe

    def _fluidStiffness(self, porosity=None):
        """M [Pa], the fluid's stiffness against bulk strain: Ew, or Ew / n with the porosity law (n the cell's
        porosity if known, else 0.4: a sphere's pressure follows its own porosity, of that order)."""
        if self.pressureLaw != "porosity":
            return self.fluidModulus
        return self.fluidModulus / (porosity if porosity else 0.4)

    def _ballStiffness(self):
        return fluid_stiffness.ballStiffness(self._fluidStiffness(), self._bodies.radii, self._core.sphereRadii())

    def _wallImages(self):
        """Whether the core fits with wall images: the attribute, or with None on below divergence.MIN_DAMPING."""
        return self.wallImages if self.wallImages is not None else self._damping() < divergence.MIN_DAMPING

    def _damping(self):
        """The local damping of the scene's NewtonIntegrator (0 if there is none); the integrator is looked up at
        each (re)build, so that an update only reads its attribute."""
        newton = self.__dict__.get("_newton")
        if newton is None:
            newton = next((e for e in O.engines if isinstance(e, NewtonIntegrator)), False)
            self.__dict__["_newton"] = newton
        return float(newton.damping) if newton else 0.0

    # -- the fluid update -------------------------------------------------------------------------------
    def _fluidStep(self):
        if self._pending is not None:
            self._complete()
        if self._launchedAt == O.iter:  # this step's update was started with the step and is now complete
            return
        self._begin(background=False)
        self._complete()

    def _launch(self):
        """At the start of a DEM step in which the engine will run: start the core's update in the background."""
        if (self._pending is not None or self._core is None or not self._overlapping() or self.dead
                or self.iterPeriod <= 0 or O.iter - self.iterLast < self.iterPeriod or 0 <= self.nDo <= self.nDone
                or not any(e is self for e in O.engines)):  # (after O.load: an engine of the scene before)
            return
        self._begin(background=True)
        self.__dict__["_launchedAt"] = O.iter

    def _begin(self, background):
        """Everything up to the core's update, which runs in the background (see overlap) or here."""
        if self._core is None or self.__dict__.get("_stale"):
            self._build()
        elif self._mode == "lumped" and self._bodies.changed():
            self._rescan()
        if self._every is None or self.__dict__.get("_judged") != self._judgement():
            self._judgeStiffness()
        now = O.time
        dt = 0.0 if self._lastTime is None else now - self._lastTime
        self.__dict__["_lastTime"] = now
        t0 = time.perf_counter()
        if self._mode == "lumped":  # one pressure: the walls are all it needs to read
            balls, wallPos = None, self._bodies.wallPositionsOnly()
        else:
            balls, wallPos = self._gather()
        if self.mode == "auto":
            self._auto(balls, wallPos, dt)
            if balls is None and self._mode != "lumped":
                balls, wallPos = self._gather()
        t1 = time.perf_counter()
        pending = dict(balls=balls, wallPos=wallPos, gather=t1 - t0, forces=None, background=False)
        if self._mode == "lumped":
            pending["forces"] = (None, self._lumpedForces(balls, wallPos))
        else:
            pending["background"] = background and self._overlapping()
            self._core.threads = self._coreThreads(pending["background"])  # the core may be new since last time
            if pending["background"]:
                self._core.startStep(balls, dt, wallPos)
            else:
                self._core.step(balls, dt, wallPos)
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
        if not self.__dict__.get("_stepMeasured") and self._mode != "lumped":
            self._checkTimeStep()  # the first update's core can measure the fluid's stiffness: check O.dt again
        if pending["background"]:
            self._checkWallsStill(pending["wallPos"])
        self._checkBounded(pending["balls"], pending["wallPos"])
        t2 = time.perf_counter()
        self._scatter(ballForces, wallForces)
        timers = self._timers
        timers["gather"] += pending["gather"]
        timers["core"] += pending["core"] + t2 - t1
        timers["scatter"] += time.perf_counter() - t2
        self.__dict__["_updates"] = self._updates + 1
        self.__dict__["_overlapped"] = self.__dict__.get("_overlapped", 0) + pending["background"]
        if not pending["background"]:  # the launcher started this update, so it is in place and on time
            self._keepLauncher()

    def _overlapping(self):
        """Overlap pays only for the per-sphere modes, and only on a core that YADE's threads leave free."""
        return (self.overlap and self._mode in ("coupled", "undrained") and not self.__dict__.get("_positionsSet")
                and _CORES > _core.threads())

    def _keepLauncher(self):
        """A PyRunner first in O.engines, on the engine's own schedule, starts each update with the step."""
        launcher = self._launcher
        if not self._overlapping():
            if launcher is not None:
                launcher.dead = True
            return
        if launcher is None or not any(e is launcher for e in O.engines):
            command = f"__import__('msflow.engine', fromlist=['_launch'])._launch('{self._key}')"
            engines = list(O.engines)
            launcher = next((e for e in engines if isinstance(e, PyRunner) and e.command == command), None)
            if launcher is None:  # not there after an O.load either: put one first (from the next step on)
                # nDone 1: a PeriodicEngine that never ran takes its first check as its start, a step late
                launcher = PyRunner(command=command, iterPeriod=self.iterPeriod, nDone=1)
                if not engine_list.replace([launcher] + engines):
                    return  # this update runs in step; a later one puts the launcher in
            self.__dict__["_launcher"] = launcher
        launcher.dead = False
        launcher.iterPeriod, launcher.iterLast = self.iterPeriod, self.iterLast

    def _checkWallsStill(self, wallPos):
        """The update read the walls at the start of the step: stop overlapping if an engine moved them since."""
        now = self._bodies.wallPositionsOnly()
        if now.shape == wallPos.shape and np.array_equal(now, wallPos):
            return
        self.__dict__["_positionsSet"] = True
        moved = int(np.argmax(np.abs(now - wallPos).max(axis=1))) if now.shape == wallPos.shape else 0
        print(f"MeasurementSphereFlowEngine: wall {int(self._bodies.coreWallIds()[moved])} moved between the start of "
              "the step and this engine (an engine sets positions itself): this update used the positions at the "
              "start of the step; overlap is off from now on", flush=True)

    def _checkServo(self):
        """Stop before a TriaxialStressController that ignores the fluid's stiffness starts swinging its walls."""
        if not self._core.wallCount() or not self.servoLimit:
            return  # (a drained cell is checked too: over times shorter than its drainage time it is a spring)
        balls, wallPos = self._bodies.gather() or (None, self._bodies.wallPositionsOnly())
        try:
            areas, _, volume = self._core.cellGeometry(wallPos, self._interior(balls, wallPos))
        except ValueError:  # an open cell: its fluid is no spring on the walls
            return
        worst = checkServo(self._bodies.coreWallIds(), areas, volume, self._fluidStiffness(self._cellPorosity(volume)),
                           self.servoLimit)
        self.__dict__["_servoRatio"] = worst[0] if worst else None

    def _rescan(self):
        self._log("MeasurementSphereFlowEngine: bodies were erased or appended: rescanning the scene")
        self._build()

    def _gather(self):
        """Ball and wall positions; the gather itself tells when bodies were erased or appended."""
        gathered = self._bodies.gather()
        if gathered is None:
            self._rescan()
            gathered = self._bodies.gather()
        return gathered

    def _coreThreads(self, background):
        """By default one thread in the background (YADE has the other core); else a second thread only when
        updates come at most 5 steps apart (measured: it saves 15% of the core's time at every = 1; 20 steps
        apart, waking the idle thread costs more than it saves)."""
        if self.threads or background:
            return self.threads or 1
        return 0 if self._every is not None and self._every <= 5 else 1

    def _auto(self, balls, wallPos, dt):
        previous = self.__dict__.get("_previousWalls")
        rate = 0.0
        points = balls if balls is not None and len(balls) > 1 else wallPos
        extent = float(np.ptp(points, axis=0).max()) if len(points) > 1 else 0.0
        if previous is not None and previous.shape == wallPos.shape and dt > 0 and extent > 0:
            rate = float(np.abs(wallPos - previous).max()) / dt / extent
        self.__dict__["_previousWalls"] = wallPos.copy()
        c = self.permeability * self.fluidModulus / (self.fluidDensity * self.gravity)
        number = drainageNumber(extent, c, rate)
        self.__dict__["_drainage"] = number
        try:
            self._core.cellGeometry(wallPos, self._interior(balls, wallPos))
            closed = len(wallPos) > 0
        except ValueError:
            closed = False
        rho = self._meanSphereRadius
        grain = (rho / extent) ** 2 if rho > 0 and extent > 0 else None
        choice, why = pickMode(number, self._mode, permeability=self.permeability, drained=bool(self.drainedWalls),
                               closed=closed, lumpedBelow=self.lumpedBelow, undrainedAbove=self.undrainedAbove,
                               grainRatio=grain)
        if choice != self._mode:
            self._log(f"MeasurementSphereFlowEngine (auto): {choice} ({why})")
            self._switch(choice, balls, wallPos)

    def _switch(self, mode, balls, wallPos):
        """Change mode keeping the fluid state: a lumped pressure spreads to every sphere, and back."""
        if self._mode == "lumped" and self._lumped is not None:
            self._core.setPressures(np.full(self._core.ballCount(), self._lumped["u"]))
        previous = self._mode
        self.__dict__["_mode"] = mode
        if mode == "lumped":
            u = float(np.mean(self._core.pressures())) if self._core.ballCount() and previous is not None else 0.0
            self.__dict__["_lumped"] = None
            self._lumpedForces(balls, wallPos, initial=u)
        else:
            pressures = self._core.pressures()
            self._build()
            self._core.setPressures(pressures)

    def _checkBounded(self, balls, wallPos):
        """Stop the run, naming the likely cause, once a pressure is past what the scene can hold (msflow.divergence)."""
        if self._mode == "lumped":
            u = np.array([self._lumped["u"]]) if self._lumped is not None else np.zeros(0)
        else:
            u = self._core.pressures()
        if not len(u):
            return
        k = int(np.argmax(np.abs(u)))
        largest = abs(float(u[k]))
        cached = self.__dict__.get("_bound")  # the walls' stresses change slowly: re-read them now and then
        if cached is not None and largest < 0.5 * cached[0] and self._updates - cached[1] < 50:
            return
        weight = self._bodies.volumeWeights
        mean = float(np.dot(weight, u) / self._bodies.volumeWeightSum) if self._mode != "lumped" and len(weight) else 0.0
        stresses = np.asarray(self._wallStresses(balls, wallPos), dtype=float)
        prepared = self.__dict__.get("_preparedStress")
        if prepared is None:  # the stress the specimen was prepared at: its walls' contacts at the first check
            prepared = float(np.max(stresses)) if len(stresses) and np.all(np.isfinite(stresses)) else 0.0
            self.__dict__["_preparedStress"] = prepared
        limit = divergence.bound(np.append(stresses, prepared), self.drainedPressure, self.fluidModulus, mean,
                                 self._fluidStiffness(), sealed=self._mode == "undrained")
        self.__dict__["_bound"] = (limit, self._updates)
        if largest <= limit:
            return
        ball = int(self._bodies.ballIds[k]) if self._mode != "lumped" else -1
        raise FloatingPointError(divergence.message(f"update {self._updates + 1} (O.iter {O.iter})", largest, ball,
                                                    limit, self._likelyCauses()))

    def _likelyCauses(self):
        """The settings that can have made the run diverge, worst first (msflow.divergence.causes)."""
        d = self._core.diagnostics() if self._mode != "lumped" else {"darcyStep": 0.0, "stableStep": 0.0}
        contacts = self._contactsPerBall()
        return divergence.causes(self._every or 1, self.__dict__.get("_stableEvery"), d["darcyStep"], d["stableStep"],
                                 O.dt, self.__dict__.get("_stableDt"), self.__dict__.get("_servoRatio"), self.servoLimit,
                                 self._damping(), self.forceModel, contacts, self._wallImages())

    def _contactsPerBall(self):
        return contactsPerBall(len(self._bodies.ballIds))

    def _wallStresses(self, balls, wallPos):
        """Normal stress [Pa] of the contacts on each wall of a closed cell (the force on it less this engine's
        pore force, over the wetted area), or nothing when the walls close no cell."""
        try:
            areas, inward, _ = self._core.cellGeometry(wallPos, self._interior(balls, wallPos))
        except ValueError:
            return []
        ids = self._bodies.coreWallIds()
        forces = np.array([tuple(O.forces.f(int(i))) for i in ids]).reshape(len(ids), 3)
        if self._wallForces is not None and np.shape(self._wallForces) == forces.shape:
            forces = forces - self._wallForces
        return np.abs(np.einsum("ij,ij->i", forces, inward)) / np.maximum(areas, 1e-300)

    def _cellPorosity(self, volume):
        """1 - ball volume / cell volume, floored at 0.01."""
        return max(1.0 - 4.0 / 3.0 * math.pi * self._bodies.volumeWeightSum / volume, 0.01)

    @staticmethod
    def _interior(balls, wallPos):
        """A point inside the cell: the balls' centroid, or the walls' (inside a convex cell too)."""
        if balls is not None and len(balls):
            return np.full(len(balls), 1.0 / len(balls)) @ balls  # a product: a third of mean(axis=0)'s time
        return wallPos.mean(axis=0)

    def _lumpedForces(self, balls, wallPos, initial=None):
        """One pressure for the closed cell: du = -Ew dV/V, walls loaded by u x area, balls by nothing."""
        areas, inward, volume = self._core.cellGeometry(wallPos, self._interior(balls, wallPos))
        if self._lumped is None:
            self.__dict__["_lumped"] = {"u": 0.0 if initial is None else initial, "volume": volume}
        state = self._lumped
        state["u"] -= self.fluidModulus * (volume - state["volume"]) / state["volume"]
        state["volume"] = volume
        if not math.isfinite(state["u"]):
            raise FloatingPointError("MeasurementSphereFlowEngine (lumped): non-finite pore pressure; check the walls")
        return -(state["u"] * areas)[:, None] * inward

    def _scatter(self, ballForces, wallForces):
        """Pore forces as permanent forces: they act at every DEM step until the next update."""
        bodies = self._bodies
        if ballForces is not None:
            bodies.ballForces.set(ballForces)
        elif self._ballForces is not None:  # coming from a per-ball mode: clear the balls' old forces
            bodies.ballForces.clear()
        bodies.wallForces.set(wallForces)
        self.__dict__.update(_ballForces=ballForces, _wallForces=wallForces)

    # -- queries ------------------------------------------------------------------------------------------
    def _ready(self):
        if self._pending is not None:  # a query between the start of the step and the engine: finish the update
            self._complete()
        if self._core is None:
            self._build()

    def pressures(self):
        """Pore pressure [Pa] of every body, indexed by body id (NaN for bodies that are not balls)."""
        self._ready()
        out = np.full(max(len(O.bodies), int(self._bodies.ballIds.max(initial=-1)) + 1), np.nan)
        if self._mode == "lumped" and self._lumped is not None:
            out[self._bodies.ballIds] = self._lumped["u"]
        else:
            out[self._bodies.ballIds] = self._core.pressures()
        return out

    def pressure(self, id):
        """Pore pressure [Pa] of the measurement sphere of ball ``id``."""
        p = self.pressures()
        if id < 0 or id >= len(p) or not math.isfinite(p[id]):
            raise ValueError(f"id: body {id} is not a ball the engine sees")
        return float(p[id])

    def meanPressure(self):
        """Mean pore pressure [Pa] over the balls, each weighted by its volume (r^3): a ball's share of the
        mixture volume, and the mean that the cell-volume constraint holds at -Ew dV/V (paper law). For equal
        balls it is the plain mean; in a graded packing the plain mean would count a fine ball's sphere, a
        fraction of a coarse one's volume, as much as the coarse one."""
        self._ready()
        if self._mode == "lumped" and self._lumped is not None:
            return float(self._lumped["u"])
        weight = self._bodies.volumeWeights
        if not len(weight):
            return 0.0
        return float(np.dot(weight, self._core.pressures()) / self._bodies.volumeWeightSum)

    def wallForce(self, id):
        """Pore force [N] the fluid puts on wall ``id`` at the last update."""
        self._ready()
        ids = self._bodies.coreWallIds().tolist()
        if id not in ids:
            raise ValueError(f"id: body {id} is not a wall the engine sees")
        if self._wallForces is None:
            return (0.0, 0.0, 0.0)
        return tuple(self._wallForces[ids.index(id)])

    def volumetricStrain(self, id):
        """Cumulative volumetric strain of the measurement sphere of ball ``id`` (expansion positive)."""
        self._ready()
        rows = {int(i): k for k, i in enumerate(self._bodies.ballIds)}
        if id not in rows:
            raise ValueError(f"id: body {id} is not a ball the engine sees")
        return float(self._core.volumetricStrains()[rows[id]])

    def setPressures(self, values):
        """Impose pore pressures [Pa]: one value for all balls, or an array indexed by body id."""
        self._ready()
        v = np.asarray(values, dtype=float)
        p = np.full(len(self._bodies.ballIds), float(v)) if v.ndim == 0 else v[self._bodies.ballIds]
        self._core.setPressures(p)
        if self._lumped is not None:
            self._lumped["u"] = float(p.mean())

    def diagnostics(self):
        """The core's diagnostics of the last update, with the engine's mode and interval."""
        self._ready()
        d = dict(self._core.diagnostics())
        d.update(mode=self._mode, every=self._every, drainageNumber=self._drainage, balls=len(self._bodies.ballIds),
                 walls=len(self._bodies.wallIds), overlappedUpdates=self.__dict__.get("_overlapped", 0))
        return d

    def timers(self):
        """Wall time [s] spent since the last resetTimers() in gathering positions, in the fluid model and in
        setting forces, with the number of updates since then."""
        return dict(self._timers, updates=self._updates - self.__dict__.get("_updatesAtReset", 0))

    def resetTimers(self):
        self.__dict__.update(_timers=dict.fromkeys(("gather", "core", "scatter"), 0.0), _updatesAtReset=self._updates)

    def criticalStep(self):
        """Largest stable explicit Darcy step [s] of the last update's sphere network."""
        self._ready()
        return self._core.criticalStep()

    # -- saving -------------------------------------------------------------------------------------------
    def _state(self):
        buf = io.BytesIO()
        core = self._core
        np.savez(buf, values=np.array([repr(self._values)]), ballIds=self._bodies.ballIds, pressures=core.pressures(),
                 strains=core.volumetricStrains(), reference=core.referencePositions(),
                 wallReference=core.referenceWallPositions(), disorder=np.array([core.disorderRatio()]),
                 # auto's loading rate compares the walls with these: without them its first judgement after a
                 # reload would see a standing cell and could pick lumped, flattening the pressure field
                 previousWalls=self.__dict__.get("_previousWalls", np.zeros((0, 3))),
                 meta=np.array([repr({"mode": self._mode, "every": self._every, "lastTime": self._lastTime,
                                      "updates": self._updates, "lumped": self._lumped,
                                      # (None, not NaN, before the first constrained update: literal_eval reads no nan)
                                      "cellVolume": None if math.isnan(core.cellVolume()) else core.cellVolume(),
                                      "iterLast": self.iterLast, "nDone": self.nDone})]))
        return base64.b64encode(buf.getvalue()).decode("ascii")

    def _applyState(self, text):
        data = np.load(io.BytesIO(base64.b64decode(text)))
        if not np.array_equal(data["ballIds"], self._bodies.ballIds):
            raise RuntimeError("MeasurementSphereFlowEngine: the saved fluid state is for other balls")
        core = self._core
        core.setReference(data["reference"], data["wallReference"])
        core.setPressures(data["pressures"])
        core.setVolumetricStrains(data["strains"])
        core.setDisorderRatio(float(data["disorder"][0]))
        meta = ast.literal_eval(str(data["meta"][0]))
        self.__dict__.update(_mode=meta["mode"], _every=meta["every"], _lastTime=meta["lastTime"],
                             _updates=meta["updates"], _lumped=meta["lumped"])
        core.setCellVolume(float("nan") if meta["cellVolume"] is None else meta["cellVolume"])
        if "previousWalls" in data.files and len(data["previousWalls"]):  # (scenes saved before it was kept)
            self.__dict__["_previousWalls"] = data["previousWalls"]

    def saveScene(self, path):
        """O.save(path) with the fluid state in the scene's tags; O.load(path) then O.run() carries on."""
        self._ready()
        O.tags[_TAG + self._key] = self._state()
        O.save(path)

    @classmethod
    def _fromState(cls, key, runner, text):
        data = np.load(io.BytesIO(base64.b64decode(text)))
        values = ast.literal_eval(str(data["values"][0]))
        eng = cls(_key=key, label=runner.label, **values)
        eng.iterPeriod, eng.iterLast, eng.nDone = runner.iterPeriod, runner.iterLast, runner.nDone
        eng.__dict__["_pendingState"] = text
        eng._build()
        return eng
