"""What a user asks the engine between steps: pressures, strains, forces, diagnostics, timers, saving.

Every query first completes an update begun at the start of the step (:mod:`msflow.overlap`), so it answers
for the state the step will use."""
import math

import numpy as np
from yade import O

from . import engine_state

#: Updates between two measurements of the walls' fluid stiffness for :meth:`EngineQueries.wallSpring` (it
#: follows the packing, which changes slowly; a measurement costs one strain fit per wall).
SPRING_REFRESH = 100


class EngineQueries(object):
    """The query methods of :class:`msflow.MeasurementSphereFlowEngine` (a mixin: it reads the engine's parts)."""

    def _ready(self):
        if self._pending is not None:  # a query between the start of the step and the engine: finish the update
            try:
                self._complete()
            except Exception as err:  # the update's error is the engine's, whichever PyRunner's query met it
                self.__dict__["_lastError"] = err
                raise
        if self._core is None:
            self._build()

    def _byId(self, name):
        """The balls' pressures ("pressure"), cumulative strains ("strain") or solid fractions ("solidFraction")
        indexed by body id (NaN for other bodies), kept until the fluid's state changes (an update, setPressures, a
        new core, bodies appended): a loop of per-ball queries then reads one array instead of copying the core's at
        every call."""
        self._ready()
        key = (self._updates, self._core, self._mode, self.__dict__.get("_edits", 0), len(O.bodies))
        cache = self.__dict__.setdefault("_idCache", {})
        if name not in cache or cache[name][0] != key:
            out = np.full(max(len(O.bodies), int(self._bodies.ballIds.max(initial=-1)) + 1), np.nan)
            if name == "strain":
                out[self._bodies.ballIds] = self._core.volumetricStrains()
            elif name == "solidFraction":
                out[self._bodies.ballIds] = self._core.solidFractions()
            elif self._mode == "lumped" and self._lumped.pressure is not None:
                out[self._bodies.ballIds] = self._lumped.pressure
            else:
                out[self._bodies.ballIds] = self._core.pressures()
            cache[name] = (key, out)
        return cache[name][1]

    def _ofBall(self, name, id):
        values = self._byId(name)
        if id < 0 or id >= len(values) or not math.isfinite(values[id]):
            raise ValueError(f"id: body {id} is not a ball the engine sees")
        return float(values[id])

    def pressures(self):
        """Pore pressure [Pa] of every body, indexed by body id (NaN for bodies that are not balls)."""
        return self._byId("pressure").copy()

    def pressure(self, id):
        """Pore pressure [Pa] of the measurement sphere of ball ``id``."""
        return self._ofBall("pressure", id)

    def meanPressure(self):
        """Mean pore pressure [Pa] over the balls, each weighted by its volume (r^3): a ball's share of the
        mixture volume, and the mean that the cell-volume constraint holds at -Ew dV/V (paper law). For equal
        balls it is the plain mean; in a graded packing the plain mean would count a fine ball's sphere, a
        fraction of a coarse one's volume, as much as the coarse one."""
        self._ready()
        if self._mode == "lumped" and self._lumped.pressure is not None:
            return float(self._lumped.pressure)
        weight = self._bodies.volumeWeights
        if not len(weight):
            return 0.0
        return float(np.dot(weight, self._core.pressures()) / self._bodies.volumeWeightSum)

    def wallSpring(self, groups):
        """The pore fluid's stiffness on groups of walls [N/m], as seen within a step: entry (g, h) is the outward
        pore force on the walls of group g per metre that every wall of group h moves into the cell along its
        normal, the balls held (``FluidCore.wallFluidStiffness`` summed over the groups' walls; *groups* a list of
        lists of wall body ids, a box wall a group of one, a cylinder's ring of plates one group). Measured on the
        core's update and again every SPRING_REFRESH updates. None in the lumped mode, whose one pressure is the
        cell's spring M A_g A_h / V, before the core's first update, and when the engine is dead: a servo then
        counts the cell's spring (msflow.wall_servo)."""
        if self.dead or self._core is None or self._mode == "lumped":
            return None
        cache = self.__dict__.get("_springCache")
        if cache is None or cache[0] is not self._core or self._updates - cache[1] >= SPRING_REFRESH:
            self._ready()  # only to measure: a servo's call at every step must not wait for an overlapped update
            if not self._core.diagnostics()["updates"]:
                return None
            order = {}
            for k, i in enumerate(self._bodies.coreWallIds().tolist()):
                order.setdefault(int(i), []).append(k)
            cache = (self._core, self._updates, self._core.wallFluidStiffness(), order, {})
            self.__dict__["_springCache"] = cache
        matrix, order, summed = cache[2], cache[3], cache[4]
        key = tuple(tuple(int(i) for i in g) for g in groups)
        if key not in summed:  # a servo asks for the same groups at every step
            try:
                rows = [sum((order[i] for i in g), []) for g in key]
            except KeyError as err:
                raise ValueError(f"groups: body {err.args[0]} is not a wall the engine sees") from None
            summed[key] = np.array([[matrix[np.ix_(a, b)].sum() for b in rows] for a in rows])
        return summed[key].copy()

    def wallForce(self, id):
        """Pore force [N] the fluid puts on wall ``id`` at the last update."""
        self._ready()
        ids = self._bodies.coreWallIds().tolist()
        if id not in ids:
            raise ValueError(f"id: body {id} is not a wall the engine sees")
        if self._wallForces is None:
            return (0.0, 0.0, 0.0)
        return tuple(self._wallForces[ids.index(id)])

    def wallLayer(self, ids=None):
        """Body ids of the balls whose measurement spheres cut any of the walls *ids* (default: the drainedWalls),
        ascending: the layer of balls the fluid couples to those walls, as the last update's membership has it
        (at a drained wall, the layer whose approach to the drain the drain takes: doc/method.md section 10, 8.)."""
        self._ready()
        if self._mode == "lumped":
            raise ValueError("wallLayer: mode 'lumped' has one pressure for the cell, no measurement spheres")
        walls = list(self.drainedWalls) if ids is None else [int(i) for i in ids]
        unknown = [i for i in walls if i not in self._bodies.coreWallIds().tolist()]
        if unknown:
            raise ValueError(f"ids: {unknown} are not walls the engine sees")
        return self._wallLayer(walls)

    def _wallLayer(self, walls):
        """wallLayer of the wall body ids *walls*, read from the core as it stands (no update completed)."""
        order = self._bodies.coreWallIds().tolist()
        start, wall = (np.asarray(a) for a in self._core.links()[5:7])
        sphere = np.repeat(np.arange(len(start) - 1), np.diff(start))  # the sphere of each wall entry
        chosen = np.isin(wall, [k for k, i in enumerate(order) if i in walls])
        return np.sort(self._bodies.ballIds[np.unique(sphere[chosen])])

    def volumetricStrain(self, id):
        """Cumulative volumetric strain of the measurement sphere of ball ``id`` (expansion positive)."""
        return self._ofBall("strain", id)

    def solidFraction(self, id):
        """Solid fraction of the measurement sphere of ball ``id`` at the last update (the porosity law's and the
        drag's phi)."""
        return self._ofBall("solidFraction", id)

    def setPressures(self, values):
        """Impose pore pressures [Pa]: one value for all balls, or an array indexed by body id (any vapour of a
        cavitated fluid is gone: the fluid holds these pressures)."""
        self._ready()
        v = np.asarray(values, dtype=float)
        p = np.full(len(self._bodies.ballIds), float(v)) if v.ndim == 0 else v[self._bodies.ballIds]
        self._core.setPressures(p)
        self._core.setVapour(np.zeros(len(p)))
        self._lumped.set(p.mean())
        self.__dict__["_edits"] = self.__dict__.get("_edits", 0) + 1

    def diagnostics(self):
        """The core's diagnostics of the last update, with the engine's mode and interval."""
        self._ready()
        d = dict(self._core.diagnostics())
        d.update(mode=self._mode, every=self._every, drainageNumber=self._choice.drainage,
                 balls=len(self._bodies.ballIds), walls=len(self._bodies.wallIds),
                 overlappedUpdates=self._overlap.overlapped)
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

    def saveScene(self, path):
        """O.save(path) with the fluid state in the scene's tags; O.load(path) then O.run() carries on."""
        self._ready()
        engine_state.save(self, path)
