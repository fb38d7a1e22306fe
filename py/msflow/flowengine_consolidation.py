"""The consolidation of :mod:`msflow.consolidation`, run with YADE's :yref:`FlowEngine` (DEM-PFV) instead of
msflow, on the same column: the reference method of ``scripts/analytic_suite.py``.

The column of :mod:`msflow.oedometer_scene` takes a load step on its top wall, which is drained (FlowEngine's
boundary ``ymax`` at pressure 0); the five other faces are no-flux. The plain :yref:`TriaxialStressController`
holds the top wall's stress: FlowEngine adds its forces with ``addF`` before the controller runs (it is placed
right after the InteractionLoop), so the controller sees the total stress. msflow's fluid-aware servo is not
used: it counts msflow's fluid spring, which FlowEngine does not expose.

Matched laws. FlowEngine's pressure changes by ``-(K_f / n) deps_v`` in each pore, so ``K_f = Ew`` gives it
msflow's porosity law (``M_f = Ew / n``). Its conductivity is its own: the pore network's throats, scaled by
``permeabilityFactor``. :func:`conductivity` measures it as a permeameter does (a pressure drop across the
column, the flux through the bottom), and :func:`run` scales the factor so that the measured conductivity is
the one that puts T_v = *timeFactor* at the end of the run: c_v then rests on FlowEngine's own measured
conductivity and the column's measured constrained modulus, as msflow's rests on its input permeability
(which its network reproduces, doc/method.md section 4).
"""
import numpy as np
from yade import O
from yade.wrapper import FlowEngine, InteractionLoop

from . import engine_list, oedometer_scene as scene, terzaghi
from .consolidation import CHECKS, loadAndConsolidate
from .comparison_methods import FLOWENGINE_PRESETS

RHO_W, G = 1000.0, 9.81
#: -permeabilityFactor of the permeameter run: a hydraulic conductivity over rho_w g [m2/(Pa s)].
REFERENCE_FACTOR = 1e-3 / (RHO_W * G)


def interior(tsc):
    """The column's inside, between the walls' inner faces: (low corner, high corner) [m]."""
    lo = [O.bodies[tsc.wall_left_id].state.pos[0], O.bodies[tsc.wall_bottom_id].state.pos[1],
          O.bodies[tsc.wall_back_id].state.pos[2]]
    hi = [O.bodies[tsc.wall_right_id].state.pos[0], O.bodies[tsc.wall_top_id].state.pos[1],
          O.bodies[tsc.wall_front_id].state.pos[2]]
    half = 0.5 * scene.THICKNESS
    return np.array(lo) + half, np.array(hi) - half


#: The faces held at a pressure by default: the top (aabbWalls order: x-, x+, y-, y+, z-, z+) at 0.
TOP_DRAINED = {3: 0.0}


def attach(tsc, preset, fluidModulus, factor, held=None):
    """FlowEngine right after the InteractionLoop: the faces of *held* ({aabbWalls index: pressure [Pa]}, default
    :data:`TOP_DRAINED`) held at their pressures, the others no-flux."""
    held = TOP_DRAINED if held is None else held
    ids = [tsc.wall_left_id, tsc.wall_right_id, tsc.wall_bottom_id, tsc.wall_top_id, tsc.wall_back_id,
           tsc.wall_front_id]
    isPressure = [1 if k in held else 0 for k in range(6)]
    flow = FlowEngine(dead=0, bndCondIsPressure=isPressure, bndCondValue=[held.get(k, 0.0) for k in range(6)],
                      boundaryUseMaxMin=[0] * 6, wallIds=ids, wallThickness=scene.THICKNESS,
                      fluidBulkModulus=fluidModulus, permeabilityFactor=-factor, label="flow",
                      **FLOWENGINE_PRESETS[preset])
    return engine_list.insert_after(flow, InteractionLoop)


def conductivity(tsc, preset, drop=1.0):
    """FlowEngine's hydraulic conductivity [m/s] of the column in the scene with -permeabilityFactor at
    :data:`REFERENCE_FACTOR`: a pressure *drop* [Pa] across it from the bottom to the top, incompressible
    fluid, one step (the steady solve), k = rho_w g Q H / (A drop). The scene is changed: load it again."""
    lo, hi = interior(tsc)
    flow = attach(tsc, preset, 0.0, REFERENCE_FACTOR, held={2: drop, 3: 0.0})
    O.run(1, True)
    q = abs(flow.getBoundaryFlux(tsc.wall_bottom_id))
    area = (hi[0] - lo[0]) * (hi[2] - lo[2])
    return RHO_W * G * q * (hi[1] - lo[1]) / (area * drop)


class Probe(object):
    """What a consolidation reads of FlowEngine *flow* on the column of *tsc* (as :class:`msflow.consolidation.Probe`
    reads msflow): pore pressures at points, a 5 x 3 x 5 grid in the bottom tenth and a 5 x 10 x 5 grid
    through the column, since FlowEngine's pressures live in its tetrahedral pores, not at the balls."""

    def __init__(self, flow, tsc):
        self.flow, self.tsc = flow, tsc

    def _grid(self, heights, n=5):
        lo, hi = interior(self.tsc)
        across = (np.arange(n) + 0.5) / n
        return [(lo[0] + a * (hi[0] - lo[0]), lo[1] + y * (hi[1] - lo[1]), lo[2] + c * (hi[2] - lo[2]))
                for a in across for y in heights for c in across]

    def _pressures(self, points):
        return np.array([self.flow.getPorePressure(p) for p in points])

    def bottom(self):
        return float(self._pressures(self._grid((0.017, 0.05, 0.083))).mean())

    def mean(self):
        return self.flow.averagePressure()

    def largest(self):
        return float(np.nanmax(np.abs(self._pressures(self._grid((np.arange(10) + 0.5) / 10)))))

    def error(self, err):
        return str(err)


def run(modulus, fluidModulus, damping, preset="default", step=1e3, steps=40000, timeFactor=2.0, dt=None,
        checks=CHECKS, readings=400):
    """Consolidate the column in the scene (saved as ``O.saveTmp('column')``; it is loaded again first) with
    FlowEngine's *preset*; the dict of :func:`msflow.consolidation.run` (mode 'FlowEngine <preset>') with
    *conductivity* (the permeameter's k at the reference factor) and *factor* (-permeabilityFactor used).
    *dt*: O.dt of the run (default the column's)."""
    O.loadTmp("column")
    tsc = scene.controller()
    reference = conductivity(tsc, preset)
    O.loadTmp("column")
    tsc = scene.controller()
    if dt:
        O.dt = dt
    n = scene.porosity(tsc)
    stiffness = fluidModulus / n
    h = scene.height(tsc)
    u0 = terzaghi.initialRatio(modulus, stiffness) * step
    target = timeFactor * h * h / (steps * O.dt) * RHO_W * G * (1 / modulus + 1 / stiffness)
    factor = REFERENCE_FACTOR * target / reference
    if damping is not None:
        scene.newton().damping = damping
    flow = attach(tsc, preset, fluidModulus, factor)
    O.run(1, True)
    result = loadAndConsolidate(Probe(flow, tsc), tsc, h, modulus, step, steps, timeFactor, u0, checks, readings)
    result.update(mode="FlowEngine " + preset, every=1, wallImages=False, conductivity=reference, factor=factor)
    return result
