"""The bodies as the master sees them under :mod:`yade.mpy`: its own walls, and the workers' balls.

After the split the master holds no balls (``mpy`` erases them there), so :class:`MasterBodies` reads what
:class:`msflow.scene_bodies.SceneBodies` reads of the balls from the workers (:mod:`msflow.mpi_link`), in the
order a serial engine would use (ball ids ascending, or the ``ballIds`` asked for), and sends each worker the
pore forces of its own balls. The walls are read on the master, as in a serial run.
"""
import numpy as np
from yade import O
from yade.wrapper import Box, Facet, Sphere

from . import mpi_link
from .scene_bodies import PermanentForces, SceneBodies


class RemoteForces(object):
    """Ball forces for the workers: the rows of each worker's balls, scattered to it."""

    def __init__(self, link, rowsByRank):
        self.link, self.rowsByRank = link, rowsByRank  # per worker, its balls' rows in the engine's order (-1: none)

    def set(self, forces):
        forces = np.ascontiguousarray(forces, dtype=float).reshape(-1, 3)
        self.link.scatter([self._rows(forces, rows) for rows in self.rowsByRank])

    @staticmethod
    def _rows(forces, rows):
        out = np.zeros((len(rows), 3))
        keep = rows >= 0
        out[keep] = forces[rows[keep]]
        return out

    def clear(self):
        self.link.scatter([np.zeros((len(rows), 3)) for rows in self.rowsByRank])


class MasterBodies(SceneBodies):
    """SceneBodies whose balls live on the workers; ask only during the engine's update (the link is open then)."""

    def __init__(self, link, ballIds=None, wallIds=None, warn=print):
        self.link = link
        SceneBodies.__init__(self, ballIds, wallIds, warn)

    def scan(self):
        self._scanBalls()
        existing = [b for b in O.bodies if b is not None and not getattr(b, "isSubdomain", False)]
        self.existingIds = np.array([b.id for b in existing], dtype=int)
        self.signature = self._signature()
        walls = self._selectWalls(existing, {b.id: b for b in existing}, "a Box or Facet of the master (mpy keeps walls there)")
        self.ballRows = self.wallRows = None
        balls = self._positions()
        self._describeWalls(walls, balls.mean(axis=0) if len(balls) else np.zeros(3))
        self.ballForces = RemoteForces(self.link, self.workerRows)
        self.wallForces = PermanentForces(self.coreWallIds())
        used = set(self.wallIds.tolist())
        ignored = [b.id for b in existing if b.id not in used and not isinstance(b.shape, Sphere)]
        if ignored and self.warn:
            self.warn(f"MeasurementSphereFlowEngine: ignoring {len(ignored)} bodies of the master that are not walls "
                      f"(ids {ignored[:5]}{'...' if len(ignored) > 5 else ''})")
        return self

    def _scanBalls(self):
        """The workers' balls in the engine's order (ids ascending, or as asked), and where each worker's go."""
        replies = self.link.ask("balls")
        self.workerIds = [np.asarray(r[0], dtype=int) for r in replies]
        ids = np.concatenate(self.workerIds) if replies else np.zeros(0, dtype=int)
        radii = np.concatenate([r[1] for r in replies]) if replies else np.zeros(0)
        masses = np.concatenate([r[2] for r in replies]) if replies else np.zeros(0)
        row = {int(i): k for k, i in enumerate(ids)}
        wanted = sorted(row) if self.requestedBalls is None else [int(i) for i in self.requestedBalls]
        missing = [i for i in wanted if i not in row]
        if missing:
            raise ValueError(f"ballIds: bodies {missing[:5]} are not spheres of any worker's subdomain")
        take = np.array([row[i] for i in wanted], dtype=int)
        self._setBalls(wanted, radii[take], masses[take])
        where = {i: k for k, i in enumerate(wanted)}
        self.workerRows = [np.array([where.get(int(i), -1) for i in w], dtype=int) for w in self.workerIds]

    def _positions(self):
        """The balls' centres in the engine's order, or None when a worker's balls are not those scanned."""
        replies = self.link.ask("positions")
        out = np.empty((len(self.ballIds), 3))
        for (ids, pos), known, rows in zip(replies, self.workerIds, self.workerRows):
            if not np.array_equal(ids, known):
                return None
            keep = rows >= 0
            out[rows[keep]] = pos[keep]
        return out

    def changed(self):
        return not mpi_link.active() or SceneBodies.changed(self)

    def gather(self):
        if not mpi_link.active() or SceneBodies.changed(self):
            return None
        balls = self._positions()
        return None if balls is None else (balls, self.wallPositionsOnly())

    def contactStiffness(self):
        out = np.zeros(len(self.ballIds))
        for (ids, k), rows in zip(self.link.ask("contactStiffness"), self.workerRows):
            keep = rows >= 0
            out[rows[keep]] = np.asarray(k)[keep]
        return out

    def contactsPerBall(self):
        """As SceneBodies', but each real interaction counted once per ball end on its owner: ball-wall contacts
        count once, not twice (the workers share no wall contact)."""
        n = len(self.ballIds)
        return float(sum(self.link.ask("contacts"))) / n if n else None

    def wallForceTotals(self, ids):
        own = SceneBodies.wallForceTotals(self, ids)
        return own + sum(self.link.ask("wallForces", [int(i) for i in ids]))
