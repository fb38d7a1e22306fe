"""The fluid update on yade.mpy's workers (the engine's ``mpiFluid='workers'``): each worker updates the
measurement spheres of its own balls.

Each worker holds a core (:class:`msflow.core.FluidCore`) on its own balls and a halo of its neighbours', the
mirror bodies mpy keeps on it, made a part of the cell by :meth:`FluidCore.setPartition` (pkg/Partition.hpp):

* the halo must hold every ball within rho_max + r_max of an own ball (rho the measurement sphere's radius):
  the members of the own spheres and the spheres they exchange fluid with. mpy's mirrors reach only as far as
  the subdomains' boxes (the balls' bounds grown by the collider's verletDist), so :func:`widenHalo` grows each
  box by rho_max + r_max + 2 verletDist (a ball drifts up to verletDist between two detections) and has the
  next detection made at once;
* the halo's values the own spheres read are refreshed from their owners: point to point between neighbouring
  workers (``mpy``'s ``intersections``: the ids of a worker's own bodies that its neighbour mirrors, in the
  order the neighbour lists them), on a communicator of the workers alone, split from mpy's;
* sums and maxima over the cell are gathered from every worker and taken in rank order, so every worker has
  the same wall forces, sub-step count and constraint to the bit.

The master keeps the walls and the engine's decisions: it sends each update's time step and wall positions
(``update``), and receives the walls' pore forces and each worker's balls' pressures, strains, vapour and
reference positions (msflow.mpi_update). The workers set their own balls' pore forces. When mpy detects
collisions again (counted here), the halo may change: where its balls did, every worker builds its core again,
its own rows from the old core and the halo's from their owners.

Errors: the ones raised before an update's first collective step (its inputs) and after its last (the core's
check of its results) reach every rank as in msflow.mpi_link; one raised on a single worker between them would
leave the others waiting in the next collective step, as any MPI code's would.
"""
import sys
import time

import numpy as np
from yade import O
from yade.wrapper import Sphere

from .core import FluidCore
from .halo import missingNeighbours
from .scene_bodies import SceneBodies

_TAG = 7101  # (mpy's own messages use other tags)


def _mpy():
    return sys.modules["yade.mpy"]


def widenHalo(margin):
    """Every rank, at the same step: grow each subdomain's box by *margin* [m] in mpy's exchange of the boxes, so
    that the others mirror on a worker every ball within that distance of its own, and have mpy detect collisions
    at the end of this step (its ``checkAndCollide``), so that the wider halo is there for the next update.
    Idempotent for a margin already installed."""
    mp = _mpy()
    original = getattr(mp.updateDomainBounds, "msflowOriginal", mp.updateDomainBounds)
    if getattr(mp.updateDomainBounds, "msflowMargin", None) == margin:
        return False

    def updateDomainBounds(subdomains):
        if mp.rank > 0:
            shape = O.bodies[subdomains[mp.rank - 1]].shape
            shape.boundsMin = tuple(np.asarray(shape.boundsMin) - margin)
            shape.boundsMax = tuple(np.asarray(shape.boundsMax) + margin)
        original(subdomains)

    updateDomainBounds.msflowOriginal, updateDomainBounds.msflowMargin = original, margin
    mp.updateDomainBounds = updateDomainBounds
    checker = getattr(mp.checkAndCollide, "msflowOriginal", mp.checkAndCollide)

    def checkAndCollide():
        mp.checkAndCollide = checker  # once
        mp.parallelCollide()
        return False

    checkAndCollide.msflowOriginal = checker
    mp.checkAndCollide = checkAndCollide
    _countDetections(mp)
    return True


#: mpy's parallel collision detections since the halo was widened: each may change the halo (msflow's count).
detections = 0


def _countDetections(mp):
    original = mp.parallelCollide
    if getattr(original, "msflowCounted", False):
        return

    def parallelCollide(*args, **kwargs):
        global detections
        detections += 1
        return original(*args, **kwargs)

    parallelCollide.msflowCounted = True
    mp.parallelCollide = parallelCollide


class WorkerExchange(object):
    """Partition.hpp's Exchange over the workers' communicator (rank k there is mpy's rank k + 1)."""

    def __init__(self, comm, sends, receives):
        self.comm = comm
        self.sends, self.receives = sends, receives  # [(peer, rows)]: what each neighbour gets of mine, and gives me
        self.bytes = 0  # sent by refreshes since the core was built

    def refresh(self, values):
        values = np.array(values, dtype=float)
        from mpi4py import MPI
        outgoing = [np.ascontiguousarray(values[rows]) for _, rows in self.sends]
        requests = [self.comm.Isend(buf, dest=peer, tag=_TAG) for (peer, _), buf in zip(self.sends, outgoing)]
        for peer, rows in self.receives:
            buf = np.empty(len(rows))
            self.comm.Recv(buf, source=peer, tag=_TAG)
            values[rows] = buf
        MPI.Request.Waitall(requests)
        self.bytes += sum(b.nbytes for b in outgoing)
        return values

    def sum(self, values):
        return np.sum(np.array(self.comm.allgather(np.asarray(values, dtype=float))), axis=0)

    def max(self, values):
        return np.max(np.array(self.comm.allgather(np.asarray(values, dtype=float))), axis=0)


def _ownedBy(rank):
    return lambda b: b is not None and b.subdomain == rank and isinstance(b.shape, Sphere)


class WorkerFluid(object):
    """One worker's share of the fluid: its core on its own balls and its halo, rebuilt when the halo changes."""

    def __init__(self, comm, handover):
        self.comm = comm  # the workers' communicator
        self.spec = handover  # the master's core: its parameters, walls and state, per ball id
        self.subdomain = O.subD
        self.core = self.bodies = self.own = None
        self.snapshot = None
        self.builds, self.buildSeconds, self.stepSeconds = 0, 0.0, 0.0  # (for the benchmark's breakdown)

    def checkHalo(self):
        """Refuse, naming the first, the balls within the halo's width of an own ball that mpy does not mirror here
        (from the reference positions the master handed over)."""
        own, ids, _, _ = self._layout()
        state = self.spec["state"]
        missing = missingNeighbours(state["ids"], state["reference"], own, ids, self.spec["width"])
        if len(missing):
            raise RuntimeError(
                f"the halo is too thin for the measurement spheres: {len(missing)} balls (ids {list(missing[:5])}) lie "
                f"within {self.spec['width']:.3g} m (rho_max + r_max) of this worker's balls but are not mirrored here. "
                "Keep mpy.MINIMAL_INTERSECTIONS False; the engine widens mpy's halo itself (msflow.mpi_fluid.widenHalo)")

    def _layout(self):
        """Own and halo ball ids (ascending), and for every neighbour the rows it gets from me and gives me."""
        mp, me = _mpy(), _mpy().rank
        wanted = set(int(i) for i in self.spec["ballIds"])
        own = sorted(b.id for b in O.bodies if _ownedBy(me)(b) and b.id in wanted)
        halo = set()
        sends, receives = [], []
        for j in range(1, mp.numThreads):
            if j == me:
                continue
            mine = [int(i) for i in O.subD.intersections[j]] if j < len(O.subD.intersections) else []
            theirs = [int(i) for i in O.subD.mirrorIntersections[j]] if j < len(O.subD.mirrorIntersections) else []
            mine = [i for i in mine if i in wanted and _ownedBy(me)(O.bodies[i])]
            theirs = [i for i in theirs if i in wanted and O.bodies[i] is not None and _ownedBy(j)(O.bodies[i])]
            halo.update(theirs)
            sends.append((j - 1, mine))
            receives.append((j - 1, theirs))
        ids = sorted(set(own) | halo)
        return own, ids, sends, receives

    def _build(self, layout=None):
        own, ids, sends, receives = layout or self._layout()
        row = {i: k for k, i in enumerate(ids)}
        old = self._state() if self.core is not None else self.spec["state"]
        bodies = SceneBodies(ids, [], warn=None)
        balls, _ = bodies.gather()
        core = FluidCore(**self.spec["parameters"])
        core.setBalls(balls, bodies.radii)
        core.setWalls(**self.spec["walls"])
        ownSet = set(own)
        owned = np.array([i in ownSet for i in ids])
        exchange = WorkerExchange(self.comm, [(p, np.array([row[i] for i in r], dtype=int)) for p, r in sends],
                                  [(p, np.array([row[i] for i in r], dtype=int)) for p, r in receives])
        core.setPartition(owned, exchange)
        # Own rows from the state held here, halo rows from their owners.
        rows = {name: self._rows(old, name, ids, owned) for name in ("pressures", "vapour", "strains")}
        reference = np.column_stack([exchange.refresh(self._rows(old, "reference", ids, owned, k)) for k in range(3)])
        core.setReference(np.ascontiguousarray(reference), old["wallReference"])
        core.setPressures(exchange.refresh(rows["pressures"]))
        core.setVapour(np.maximum(exchange.refresh(rows["vapour"]), 0.0))
        core.setVolumetricStrains(exchange.refresh(rows["strains"]))
        core.setDisorderRatio(self.spec["disorder"])
        if old.get("cellVolume") is not None:
            core.setCellVolume(old["cellVolume"])
        core.threads = self.spec["threads"]
        self.core, self.bodies, self.own, self.exchange = core, bodies, np.array(own, dtype=int), exchange
        self.layout = (own, ids, sends, receives)
        self.ids, self.owned = np.array(ids, dtype=int), owned
        self.ownForces = SceneBodies(own, [], warn=None).ballForces if own else None
        self.snapshot = self._snapshotNow()
        self.updates = 0  # since this build (the exchange's bytes are counted from it too)

    @staticmethod
    def _rows(state, name, ids, owned, column=None):
        values = state[name] if column is None else state[name][:, column]
        byId = dict(zip(state["ids"].tolist(), values.tolist()))
        return np.array([byId.get(i, 0.0) if o else 0.0 for i, o in zip(ids, owned)])

    def _state(self):
        c = self.core
        keep = self.owned
        return dict(ids=self.ids[keep], pressures=c.pressures()[keep], vapour=c.vapour()[keep],
                    strains=c.volumetricStrains()[keep], reference=c.referencePositions()[keep],
                    wallReference=c.referenceWallPositions(),
                    cellVolume=None if np.isnan(c.cellVolume()) else c.cellVolume())

    @staticmethod
    def _snapshotNow():
        """What tells that the halo may have changed: mpy's detections, counted (widenHalo), and the subdomain."""
        return detections, id(O.subD)

    def update(self, dt, wallPos):
        """One update: rebuild if mpy's halo changed (every worker agrees), step, set the own balls' forces; the
        reply for the master."""
        layout = None
        if self.core is not None and self._snapshotNow() != self.snapshot:  # mpy detected: the same halo, most often
            layout = self._layout()
            self.snapshot = self._snapshotNow()
        changed = self.core is None or (layout is not None and layout != self.layout)
        if self.comm.allreduce(int(changed)) > 0:
            t = time.perf_counter()
            self._build(layout)
            self.builds += 1
            self.buildSeconds += time.perf_counter() - t
        gathered = self.bodies.gather()
        if gathered is None:  # mpy moved mirror bodies: the same ids, found again
            self.bodies.scan()
            gathered = self.bodies.gather()
        t = time.perf_counter()
        self.core.step(gathered[0], dt, np.asarray(wallPos, dtype=float))
        self.stepSeconds += time.perf_counter() - t
        keep = self.owned
        if self.ownForces is not None:
            self.ownForces.set(np.ascontiguousarray(self.core.ballForces()[keep]))
        self.updates += 1
        reply = self._state()
        reply.update(wallForces=self.core.wallForces(), halo=int(len(keep) - keep.sum()), own=int(keep.sum()),
                     bytesPerUpdate=self.exchange.bytes / self.updates, builds=self.builds, buildSeconds=self.buildSeconds,
                     stepSeconds=self.stepSeconds)
        return reply

    def ballForces(self):
        """The own balls' ids and pore forces of the last update (the master's check compares them)."""
        return self.ids[self.owned], self.core.ballForces()[self.owned]
