"""The master's side of the fluid update on yade.mpy's workers (the engine's ``mpiFluid``; the workers' side is
:mod:`msflow.mpi_fluid`).

``mpiFluid='master'`` (the default) keeps the update on the master (:mod:`msflow.mpi_link`). With ``'workers'``
the master makes the first update after a split itself, on every ball, which also measures what the checks
need of the whole cell (the fluid's stiffness against O.dt, the servo check); during that step every rank widens
mpy's halo (:func:`msflow.mpi_fluid.widenHalo`). From the next update on it hands the update over: it sends its
core's parameters, walls and state once (``handover``), and then each update's time step and wall positions
(``update``); the workers update their own spheres and set their balls' forces, and send back the walls' forces
and their balls' pressures, strains, vapour and reference positions, which the master's core takes, so that its
queries, checks, ``saveScene`` and a later merge see the fluid as it is. ``'check'`` does the same and also
updates the master's core on every ball from the same positions, and keeps the largest differences
(:attr:`MeasurementSphereFlowEngine.mpiCheck`): the test of the workers' update against the serial one.

When O.dt or NewtonIntegrator's damping changes, the master makes the next update itself (its core holds the
fluid as the workers left it), which judges the interval and the time step again, and hands over again at the
one after. What the workers' update does not do yet: ``auto``'s later choices (the mode of the first update is
kept), the lumped mode (its one pressure stays on the master) and the overlap.
"""
import time

import numpy as np
from yade import O

from . import halo, mpi_fluid


class WorkersUpdate(object):
    """The master's state of the workers' update: handed over or not, and the check's differences."""

    def __init__(self):
        self.handedOver = False
        self.widened = False
        self.commSplit = False  # the workers have their communicator for this core
        self.handovers = 0  # since the engine was made
        self.check = {}     # the largest relative differences from the master's own update ('check')
        self.halo = None    # per worker at the last update: (own balls, halo balls, bytes its refreshes send per update)
        self.reach = None   # rho_max + r_max [m], what the halo must hold (msflow.halo.haloWidth)
        self.margin = None  # how far mpy's halo was widened [m]
        self.rows = None    # per worker, its balls' ids and their rows in the engine's order
        self.work = None    # per worker: its core's builds, and the seconds they and its updates took

    def reset(self):
        """A new core on the master (a rescan, a new split): the next update is the master's again."""
        self.handedOver = self.widened = self.commSplit = False
        self.rows = None

    def takes(self, eng):
        """Whether the workers make this update: handed over, or handed over now. After a change of O.dt or of the
        damping the master makes one update itself, which judges the interval and the time step again (its core
        holds the fluid as the workers left it), and hands over again at the next."""
        if eng.mpiFluid == "master":
            self.handedOver = False  # (the workers' cores miss these updates: hand over afresh if asked again)
            return False
        if self.handedOver and eng.__dict__.get("_judged") != (O.dt, eng._damping()):
            self.handedOver = False
            eng._log("MeasurementSphereFlowEngine: O.dt or the damping changed: the master updates once and judges again")
        if not self.handedOver and self.ready(eng):
            self.handOver(eng)
        return self.handedOver

    def ready(self, eng):
        """Whether the master's core can hand the update over at this one."""
        from .mpi_bodies import MasterBodies
        return (self.widened and isinstance(eng._bodies, MasterBodies) and eng._mode in ("coupled", "undrained")
                and eng.__dict__.get("_judged") == (O.dt, eng._damping()) and eng._checks.stepMeasured
                and eng._core.diagnostics()["updates"] > 0)

    def widen(self, eng):
        """Every rank grows mpy's halo now (the master's update goes on as usual this step)."""
        self.reach = halo.haloWidth(eng._core.sphereRadii(), eng._bodies.radii)
        margin = self.reach + 2 * _verletDist()
        eng._link.ask("widen", margin)
        mpi_fluid.widenHalo(margin)
        self.widened, self.margin = True, margin

    def handOver(self, eng):
        core = eng._core
        spec = dict(ballIds=eng._bodies.ballIds, parameters=dict(core._values), walls=eng._wallSpec,
                    disorder=core.disorderRatio(), threads=eng._core.stepThreads(),
                    width=self.reach,
                    state=dict(ids=eng._bodies.ballIds, pressures=core.pressures(), vapour=core.vapour(),
                               strains=core.volumetricStrains(), reference=core.referencePositions(),
                               wallReference=core.referenceWallPositions(),
                               cellVolume=None if np.isnan(core.cellVolume()) else core.cellVolume()))
        from mpi4py import MPI
        spec["newComm"] = not self.commSplit  # (the workers' communicator: split once per core of the master)
        split = (lambda comm: comm.Split(MPI.UNDEFINED, 0)) if spec["newComm"] else None
        eng._link.ask("handover", spec, between=split)
        self.handedOver = self.commSplit = True
        self.handovers += 1
        eng._log(f"MeasurementSphereFlowEngine: the workers update the fluid from update {eng._updates + 1} on "
                 f"(halo {spec['width']:.3g} m)")

    def step(self, eng):
        """One update by the workers (and, with 'check', by the master too)."""
        now = O.time
        dt = 0.0 if eng._lastTime is None else now - eng._lastTime
        eng.__dict__["_lastTime"] = now
        t0 = time.perf_counter()
        wallPos = eng._bodies.wallPositionsOnly()
        replies = eng._link.ask("update", (dt, wallPos))
        t1 = time.perf_counter()
        state = self._assemble(eng, replies)
        checking = eng.mpiFluid == "check"
        if checking:
            self._compare(eng, state, replies, dt)
        else:
            self._keep(eng._core, state, replies[0])
        wallForces = np.asarray(replies[0]["wallForces"])
        eng._checks.bounded(eng, None, wallPos)
        t2 = time.perf_counter()
        eng._bodies.wallForces.set(wallForces)
        eng.__dict__.update(_ballForces=None, _wallForces=wallForces)
        self.halo = [(r["own"], r["halo"], r["bytesPerUpdate"]) for r in replies]
        self.work = [dict(builds=r["builds"], buildSeconds=r["buildSeconds"], stepSeconds=r["stepSeconds"])
                     for r in replies]
        timers = eng._timers
        timers["gather"] += t1 - t0  # (the workers' update, as the master waits for it)
        timers["core"] += t2 - t1
        timers["scatter"] += time.perf_counter() - t2
        eng.__dict__["_updates"] = eng._updates + 1

    def _assemble(self, eng, replies):
        """The workers' rows in the engine's order of the balls (each worker's rows found once: its balls stay)."""
        ids = eng._bodies.ballIds
        cached = self.rows
        fresh = cached is not None and len(cached) == len(replies) and \
            all(np.array_equal(c[0], r["ids"]) for c, r in zip(cached, replies))
        if not fresh:
            row = {int(i): k for k, i in enumerate(ids)}
            cached = self.rows = [(np.array(r["ids"]), np.array([row[int(i)] for i in r["ids"]], dtype=int))
                                               for r in replies]
        out = dict(pressures=np.empty(len(ids)), strains=np.empty(len(ids)), vapour=np.empty(len(ids)),
                   reference=np.empty((len(ids), 3)))
        seen = 0
        for (_, rows), r in zip(cached, replies):
            seen += len(rows)
            for name in out:
                out[name][rows] = r[name]
        if seen != len(ids):
            raise RuntimeError(f"MeasurementSphereFlowEngine: the workers updated {seen} of the {len(ids)} balls")
        return out

    @staticmethod
    def _keep(core, state, reply):
        core.setReference(np.ascontiguousarray(state["reference"]), reply["wallReference"])
        core.setPressures(state["pressures"])
        core.setVapour(state["vapour"])
        core.setVolumetricStrains(state["strains"])
        if reply["cellVolume"] is not None:
            core.setCellVolume(reply["cellVolume"])

    def _compare(self, eng, state, replies, dt):
        """'check': the master's own update from the same positions, and the largest differences (relative to the
        largest value of each)."""
        balls, wallPos = eng._gather()
        eng._core.step(balls, dt, wallPos)
        forces = np.empty((len(balls), 3))
        row = {int(i): k for k, i in enumerate(eng._bodies.ballIds)}
        for ids, f in eng._link.ask("ballForces"):
            forces[[row[int(i)] for i in ids]] = f

        def rel(a, b):
            a, b = np.asarray(a), np.asarray(b)
            scale = np.max(np.abs(b)) if b.size else 0.0
            return float(np.max(np.abs(a - b)) / scale) if scale > 0 else float(np.max(np.abs(a - b), initial=0.0))

        # A wall's force is its pressure times its area: its difference over the largest pressure times that area
        # is the pressures' relative difference at the wall (the wall forces' own largest can be far smaller).
        scale = np.max(np.abs(eng._core.pressures()), initial=0.0) * np.maximum(eng._core.wettedAreas(), 1e-300)
        found = dict(pressures=rel(state["pressures"], eng._core.pressures()),
                     strains=rel(state["strains"], eng._core.volumetricStrains()),
                     ballForces=rel(forces, eng._core.ballForces()),
                     wallForces=max(rel(r["wallForces"], eng._core.wallForces()) for r in replies),
                     wallPressures=max(float(np.max(np.linalg.norm(np.asarray(r["wallForces"]) - eng._core.wallForces(),
                                                                   axis=1) / scale, initial=0.0)) for r in replies))
        for k, v in found.items():
            self.check[k] = max(self.check.get(k, 0.0), v)


def _verletDist():
    from yade.wrapper import InsertionSortCollider
    collider = next((e for e in O.engines if isinstance(e, InsertionSortCollider)), None)
    return max(float(collider.verletDist), 0.0) if collider is not None else 0.0
