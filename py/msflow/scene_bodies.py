"""The bodies of a YADE scene as the fluid sees them, and the bulk paths that read their positions.

Per-body Python attribute access is the cost trap of a Python adapter (about 0.2-6 us a body). Positions
come from ``yade._utils.coordsAndDisplacements`` (one C++ call per axis, which builds Python lists; the
core's ``stackAxes`` reads them into numpy: about 0.07-0.09 us a body for all three axes); it lists existing
bodies in id order and skips erased ones, so rows are mapped to ids, and the map is rebuilt when the
scene's body count changes. Radii and wall shapes are read once per scan (balls do not change size
during a test). Forces go back through ``O.forces.setPermF``, one call per body (YADE 2023.02a has no
bulk setter), with YADE's own Vector3 objects (see :class:`PermanentForces`).
"""
import collections

import numpy as np
from yade import O, Vector3
from yade import _utils
from yade.wrapper import Box, Facet, Sphere

from . import _core


def contactsPerBall(nBalls):
    """Real interactions of the scene (ball-ball and ball-wall) per ball, twice counted: a frictional packing at
    rest has about 4 to 6, a cloud of balls flying about next to none; None without balls."""
    return 2.0 * sum(1 for i in O.interactions if i.isReal) / nBalls if nBalls else None


def _vec(v):
    return np.array([v[0], v[1], v[2]], dtype=float)


def boxInnerFace(body, centre):
    """A Box wall's inner face: its unit normal (across the box's thinnest extent, towards *centre*) and the
    offset from the box's centre to the face."""
    ext = _vec(body.shape.extents)
    axis = int(np.argmin(ext))
    n = _vec(body.state.ori * Vector3.Unit(axis))
    if np.dot(centre - _vec(body.state.pos), n) < 0:
        n = -n
    return n, n * ext[axis]


class PermanentForces:
    """Sets YADE permanent forces on a fixed list of bodies, from an (n, 3) array.

    setPermF converts a tuple or list to a Vector3 through a Boost.Python sequence converter, about 0.15 us
    a call, while a Vector3 passes as it is. So the forces are written (by the core's ``fillVector3s``)
    into Vector3 objects kept for the purpose, and those are passed: about 0.09 us a body in all, against
    0.23 us for a loop over ``forces.tolist()``. A YADE whose Vector3 is not an Eigen::Vector3d underneath
    (a high-precision build) falls back to tuples.
    """

    def __init__(self, ids):
        self.ids = [int(i) for i in ids]
        self.vectors = [Vector3() for _ in self.ids]
        self.direct = self._canFill()

    def _canFill(self):
        try:
            _core.fillVector3s(self.vectors[:1], np.zeros((min(len(self.vectors), 1), 3)))
            return True
        except ValueError:
            return False

    def set(self, forces):
        forces = np.ascontiguousarray(forces, dtype=float).reshape(-1, 3)
        if len(forces) != len(self.ids):
            raise ValueError(f"forces: expected {len(self.ids)} rows, got {len(forces)}")
        setPermF = O.forces.setPermF
        if self.direct:
            _core.fillVector3s(self.vectors, forces)
            collections.deque(map(setPermF, self.ids, self.vectors), maxlen=0)  # the calls, without a Python loop
        else:
            collections.deque(map(setPermF, self.ids, forces.tolist()), maxlen=0)

    def clear(self):
        self.set(np.zeros((len(self.ids), 3)))


class SceneBodies:
    """Balls and walls of the current scene: ids, radii, wall geometry, and bulk position gathers."""

    def __init__(self, ballIds=None, wallIds=None, warn=print):
        self.requestedBalls, self.requestedWalls, self.warn = ballIds, wallIds, warn
        self.scan()

    # -- scanning -------------------------------------------------------------------------------------
    def scan(self):
        """Read which bodies exist and what they are. Call again after bodies were erased or appended."""
        existing = [b for b in O.bodies if b is not None]
        self.existingIds = np.array([b.id for b in existing], dtype=int)
        self.signature = self._signature()
        byId = {b.id: b for b in existing}
        balls = []
        wanted = self.requestedBalls if self.requestedBalls is not None else [b.id for b in existing if isinstance(b.shape, Sphere)]
        for i in wanted:
            b = byId.get(i)
            if b is None or not isinstance(b.shape, Sphere):
                raise ValueError(f"ballIds: body {i} is not an existing sphere")
            balls.append(b)
        walls = self._selectWalls(existing, byId, "an existing Box or Facet")
        used = {b.id for b in balls} | {b.id for b in walls}
        ignored = [b.id for b in existing if b.id not in used]
        self._setBalls([b.id for b in balls], [b.shape.radius for b in balls], [b.state.mass for b in balls])
        row = {int(i): k for k, i in enumerate(self.existingIds)}
        self.ballRows = np.array([row[int(i)] for i in self.ballIds], dtype=int)
        self.wallRows = np.array([row[int(i)] for i in self.wallIds], dtype=int)
        centre = np.array([_vec(b.state.pos) for b in balls]).mean(axis=0) if balls else np.zeros(3)
        self._describeWalls(walls, centre)
        self.ballForces, self.wallForces = PermanentForces(self.ballIds), PermanentForces(self.coreWallIds())
        if ignored and self.warn:
            self.warn(f"MeasurementSphereFlowEngine: ignoring {len(ignored)} bodies that are neither balls nor walls "
                      f"(ids {ignored[:5]}{'...' if len(ignored) > 5 else ''})")
        return self

    def _selectWalls(self, existing, byId, what):
        """The wall bodies asked for (all Boxes and Facets by default), kept with their ids and states."""
        wanted = self.requestedWalls if self.requestedWalls is not None else \
            [b.id for b in existing if isinstance(b.shape, (Box, Facet))]
        walls = []
        for i in wanted:
            b = byId.get(i)
            if b is None or not isinstance(b.shape, (Box, Facet)):
                raise ValueError(f"wallIds: body {i} is not {what}")
            walls.append(b)
        self.wallIds = np.array([b.id for b in walls], dtype=int)
        self.wallStates = [b.state for b in walls]  # kept: looking a body up by id costs more than reading it
        return walls

    def _setBalls(self, ids, radii, masses):
        self.ballIds = np.array(ids, dtype=int).reshape(-1)
        self.radii = np.array(radii, dtype=float).reshape(-1)
        self.masses = np.array(masses, dtype=float).reshape(-1)
        self.volumeWeights = self.radii ** 3  # ball volume / (4 pi / 3)
        self.graded = bool(len(self.radii)) and float(self.radii.min()) < float(self.radii.max())
        self.volumeWeightSum = float(self.volumeWeights.sum())

    def _describeWalls(self, walls, centre):
        """Boxes become planes on their inner face (normal towards the balls); facets stay triangles."""
        self.planeIndex, self.facetIndex = [], []
        self.planeNormals, self.planeOffsets, self.facetVertices = [], [], []
        for k, b in enumerate(walls):
            pos, ori = _vec(b.state.pos), b.state.ori
            if isinstance(b.shape, Box):
                n, offset = boxInnerFace(b, centre)
                self.planeIndex.append(k)
                self.planeNormals.append(n)
                self.planeOffsets.append(offset)
            else:
                v = np.array([pos + _vec(ori * x) for x in b.shape.vertices])
                self.facetIndex.append(k)
                self.facetVertices.append(v)
        self.planeNormals = np.array(self.planeNormals).reshape(-1, 3)
        self.planeOffsets = np.array(self.planeOffsets).reshape(-1, 3)
        self.facetVertices = np.array(self.facetVertices).reshape(-1, 3, 3)
        # The core numbers planes first, then facets.
        self.coreWallOrder = np.array(self.planeIndex + self.facetIndex, dtype=int)

    def _signature(self):
        return (len(O.bodies), len(_utils.coordsAndDisplacements(0)[0]))

    def changed(self):
        """True when bodies were erased or appended since the last scan (one axis read: for paths that do
        not gather every position anyway)."""
        return self._signature() != self.signature

    # -- bulk gathers ---------------------------------------------------------------------------------
    def allPositions(self):
        """(n_existing, 3) positions of every existing body, rows in id order."""
        axis = _utils.coordsAndDisplacements  # (coordinates, displacements) along one axis
        return _core.stackAxes(axis(0)[0], axis(1)[0], axis(2)[0])

    def gather(self):
        """Ball centres (n, 3) and the core's wall positions (planes' inner-face points, facets' bodies),
        or None when bodies were erased or appended since the last scan (the rows no longer match)."""
        allPos = self.allPositions()
        if allPos.shape[0] != len(self.existingIds) or len(O.bodies) != self.signature[0]:
            return None
        return np.ascontiguousarray(allPos[self.ballRows]), self.coreWallPositions(allPos[self.wallRows])

    def wallPositionsOnly(self):
        """The core's wall positions, read body by body (cheaper than a full gather for a few walls)."""
        flat = []
        for state in self.wallStates:
            p = state.pos
            flat += (p[0], p[1], p[2])
        return self.coreWallPositions(np.array(flat).reshape(-1, 3))

    def coreWallPositions(self, wallBodyPos):
        """Body positions of the walls (scene order) -> positions in the core's order (planes, then facets)."""
        planes = wallBodyPos[self.planeIndex] + self.planeOffsets if len(self.planeIndex) else np.zeros((0, 3))
        facets = wallBodyPos[self.facetIndex] if len(self.facetIndex) else np.zeros((0, 3))
        return np.ascontiguousarray(np.vstack([planes, facets]))

    def contactStiffness(self):
        """Per ball, the largest over the three axes of sum kn n_axis^2 over its real contacts [N/m]: the stiffness
        its contacts give it along an axis (normal stiffness only, as YADE's GlobalStiffnessTimeStepper counts it)."""
        row = {int(i): k for k, i in enumerate(self.ballIds)}
        out = np.zeros((len(self.ballIds), 3))
        for i in O.interactions:
            phys = i.phys
            kn = getattr(phys, "kn", 0.0) if i.isReal else 0.0
            if kn <= 0:
                continue
            n = i.geom.normal
            k = kn * np.array((n[0] * n[0], n[1] * n[1], n[2] * n[2]))
            for body in (i.id1, i.id2):
                r = row.get(body)
                if r is not None:
                    out[r] += k
        return out.max(axis=1)

    def contactsPerBall(self):
        """:func:`contactsPerBall` of these balls."""
        return contactsPerBall(len(self.ballIds))

    def wallForceTotals(self, ids):
        """(len(ids), 3) total forces on the walls *ids* as O.forces has them now [N]."""
        return np.array([tuple(O.forces.f(int(i))) for i in ids]).reshape(len(ids), 3)

    def coreWallIds(self):
        """Body ids of the walls in the core's order."""
        return self.wallIds[self.coreWallOrder] if len(self.wallIds) else self.wallIds
