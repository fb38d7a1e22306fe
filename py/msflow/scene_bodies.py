"""The bodies of a YADE scene as the fluid sees them, and the bulk paths that read their positions.

Per-body Python attribute access is the cost trap of a Python adapter (about 0.2-6 us a body). Positions
come from ``yade._utils.coordsAndDisplacements`` (one C++ call per axis, about 0.13 us a body for all
three into numpy); it lists existing bodies in id order and skips erased ones, so rows are mapped to
ids, and the map is rebuilt when the scene's body count changes. Radii and wall shapes are read once
per scan (balls do not change size during a test).
"""
import numpy as np
from yade import O, Vector3
from yade import _utils
from yade.wrapper import Box, Facet, Sphere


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
        balls, walls, ignored = [], [], []
        wanted = self.requestedBalls if self.requestedBalls is not None else [b.id for b in existing if isinstance(b.shape, Sphere)]
        for i in wanted:
            b = byId.get(i)
            if b is None or not isinstance(b.shape, Sphere):
                raise ValueError(f"ballIds: body {i} is not an existing sphere")
            balls.append(b)
        wantedWalls = self.requestedWalls if self.requestedWalls is not None else \
            [b.id for b in existing if isinstance(b.shape, (Box, Facet))]
        for i in wantedWalls:
            b = byId.get(i)
            if b is None or not isinstance(b.shape, (Box, Facet)):
                raise ValueError(f"wallIds: body {i} is not an existing Box or Facet")
            walls.append(b)
        used = {b.id for b in balls} | {b.id for b in walls}
        ignored = [b.id for b in existing if b.id not in used]
        self.ballIds = np.array([b.id for b in balls], dtype=int)
        self.radii = np.array([b.shape.radius for b in balls], dtype=float)
        self.masses = np.array([b.state.mass for b in balls], dtype=float)
        self.wallIds = np.array([b.id for b in walls], dtype=int)
        row = {int(i): k for k, i in enumerate(self.existingIds)}
        self.ballRows = np.array([row[int(i)] for i in self.ballIds], dtype=int)
        self.wallRows = np.array([row[int(i)] for i in self.wallIds], dtype=int)
        centre = np.array([_vec(b.state.pos) for b in balls]).mean(axis=0) if balls else np.zeros(3)
        self._describeWalls(walls, centre)
        if ignored and self.warn:
            self.warn(f"MeasurementSphereFlowEngine: ignoring {len(ignored)} bodies that are neither balls nor walls "
                      f"(ids {ignored[:5]}{'...' if len(ignored) > 5 else ''})")
        return self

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
        cols = [np.asarray(_utils.coordsAndDisplacements(a)[0]) for a in range(3)]
        return np.column_stack(cols)

    def gather(self):
        """Ball centres (n, 3) and the core's wall positions (planes' inner-face points, facets' bodies),
        or None when bodies were erased or appended since the last scan (the rows no longer match)."""
        allPos = self.allPositions()
        if allPos.shape[0] != len(self.existingIds) or len(O.bodies) != self.signature[0]:
            return None
        return np.ascontiguousarray(allPos[self.ballRows]), self.coreWallPositions(allPos[self.wallRows])

    def wallPositionsOnly(self):
        """The core's wall positions, read body by body (cheaper than a full gather for a few walls)."""
        pos = np.array([_vec(O.bodies[int(i)].state.pos) for i in self.wallIds]).reshape(-1, 3)
        return self.coreWallPositions(pos)

    def coreWallPositions(self, wallBodyPos):
        """Body positions of the walls (scene order) -> positions in the core's order (planes, then facets)."""
        planes = wallBodyPos[self.planeIndex] + self.planeOffsets if len(self.planeIndex) else np.zeros((0, 3))
        facets = wallBodyPos[self.facetIndex] if len(self.facetIndex) else np.zeros((0, 3))
        return np.ascontiguousarray(np.vstack([planes, facets]))

    def coreWallIds(self):
        """Body ids of the walls in the core's order."""
        return self.wallIds[self.coreWallOrder] if len(self.wallIds) else self.wallIds
