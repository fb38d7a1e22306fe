"""Mandel's problem (:mod:`msflow.mandel`) in YADE, on the column of :mod:`msflow.oedometer_scene`, with msflow or
YADE's FlowEngine (``scripts/analytic_suite.py``, case 'mandel').

The column turned into Mandel's specimen: its two x walls keep their total stress (the controller's goal1, the
confining stress) and are drained; the z walls are held (plane strain) and closed; the bottom wall is held and the
top one, under stress control, takes the load step: rigid, frictionless plates (the walls' friction is 0). The
half-width a is half the distance between the x walls; the flow runs along x, so the result does not depend on
the column's height. The centre's pressure is read over the balls (msflow) or at points (FlowEngine) within a
tenth of the width of the middle plane x = 0.
"""
import time

import numpy as np
from yade import O
from yade.wrapper import NewtonIntegrator

from . import engine_list, flowengine_consolidation as fc, mandel, oedometer_scene as scene
from .engine import MeasurementSphereFlowEngine

RHO_W, G = 1000.0, 9.81
#: The centre's slab: balls (or points) within this share of the width of the middle plane, either side.
CENTRE = 0.1


def configure(tsc, settle=2000):
    """The column of *tsc* as Mandel's specimen (module docstring), its walls given *settle* steps to take the
    x walls' stress; saved as ``O.saveTmp('mandel')``."""
    tsc.stressMask = 3
    tsc.goal1 = tsc.goal2
    tsc.goal3 = 0.0
    tsc.wall_bottom_activated = False
    O.bodies[tsc.wall_bottom_id].state.vel = (0, 0, 0)
    O.run(settle, True)
    O.saveTmp("mandel")
    return tsc


def width(tsc):
    """Distance between the inner faces of the x walls [m]."""
    return O.bodies[tsc.wall_right_id].state.pos[0] - O.bodies[tsc.wall_left_id].state.pos[0] - scene.THICKNESS


def _middle(tsc):
    return 0.5 * (O.bodies[tsc.wall_right_id].state.pos[0] + O.bodies[tsc.wall_left_id].state.pos[0])


def skeleton(step, steps=20000, damping=0.7):
    """(nu, E, G, K) of the dry skeleton (:func:`msflow.mandel.elasticFromPlaneStrain`) from a dry load *step* [Pa]
    on the scene saved as 'mandel' (loaded first; the scene is changed: load it again afterwards)."""
    O.loadTmp("mandel")
    tsc = scene.controller()
    scene.newton().damping = damping
    h0, w0 = scene.height(tsc), width(tsc)
    scene.loadStep(tsc, step)
    O.run(steps, True)
    return mandel.elasticFromPlaneStrain(step, (h0 - scene.height(tsc)) / h0, (w0 - width(tsc)) / w0)


class MsflowCentre(object):
    """The centre's and the whole's pressure of msflow's engine *fluid* [Pa]: the volume-weighted mean over the
    balls in the centre's slab, and :meth:`meanPressure`."""

    def __init__(self, fluid, tsc):
        self.fluid, self.tsc = fluid, tsc
        self.ids = np.array(scene.ballIds(), dtype=int)
        self.weights = np.array([O.bodies[int(i)].shape.radius for i in self.ids]) ** 3

    def centre(self):
        x = np.array([O.bodies[int(i)].state.pos[0] for i in self.ids]) - _middle(self.tsc)
        inside = np.abs(x) < CENTRE * width(self.tsc)
        p = self.fluid.pressures()[self.ids[inside]]
        return float(np.dot(self.weights[inside], p) / self.weights[inside].sum())

    def mean(self):
        return self.fluid.meanPressure()


class FlowEngineCentre(object):
    """The same two of FlowEngine *flow*: the mean of its pressures at 3 x 5 x 5 points of the centre's slab, and
    its :yref:`FlowEngine.averagePressure`."""

    def __init__(self, flow, tsc):
        self.flow, self.tsc = flow, tsc

    def centre(self):
        lo, hi = fc.interior(self.tsc)
        xs = _middle(self.tsc) + np.array([-0.5, 0.0, 0.5]) * CENTRE * width(self.tsc)
        across = (np.arange(5) + 0.5) / 5
        points = [(x, lo[1] + a * (hi[1] - lo[1]), lo[2] + c * (hi[2] - lo[2])) for x in xs for a in across
                  for c in across]
        return float(np.mean([self.flow.getPorePressure(p) for p in points]))

    def mean(self):
        return self.flow.averagePressure()


def permeability(elastic, fluidStiffness, timeFactor, steps):
    """k [m/s] that brings T = c t / a^2 to *timeFactor* after *steps* steps of the current O.dt, for the skeleton
    *elastic* (nu, E, G, K) and a fluid of stiffness M_f [Pa] in the scene saved as 'mandel'."""
    nu, _, g, k = elastic
    nuU, _ = mandel.undrained(g, k, fluidStiffness)
    a = 0.5 * width(scene.controller())
    return RHO_W * G * timeFactor * a * a / (steps * O.dt) / mandel.coefficient(1.0, g, nu, nuU)


def _attach_msflow(tsc, k, fluidModulus, settings, servo, gain):
    fluid = MeasurementSphereFlowEngine(label="fluid", verbose=False, pressureLaw="porosity", fluidModulus=fluidModulus,
                                        permeability=k, drainedWalls=[tsc.wall_left_id, tsc.wall_right_id], **settings)
    engine_list.insert_before(fluid, NewtonIntegrator)
    if servo == "msflow":
        scene.cell(tsc).fluid_servo(gain)
    return MsflowCentre(fluid, tsc), fluid


def _attach_flowengine(tsc, k, fluidModulus, preset, reference):
    flow = fc.attach(tsc, preset, fluidModulus, fc.REFERENCE_FACTOR * k / reference, held={0: 0.0, 1: 0.0})
    return FlowEngineCentre(flow, tsc), None


def _follow(probe, fluid, rate, p0, chunk, readings):
    """Run *readings* chunks of *chunk* steps, reading (T, centre p / p0, mean p / p0) after each, T = *rate* x the
    time since the start: (history, wall time [s] of the DEM steps, the engine's message if the run stopped)."""
    t0, history, running = O.time, [], 0.0
    try:
        while len(history) < readings:
            clock = time.time()
            O.run(chunk, True)
            running += time.time() - clock
            history.append(((O.time - t0) * rate, probe.centre() / p0, probe.mean() / p0))
    except Exception as err:  # the run stopped: report it
        return history, running, str(getattr(fluid, "lastError", None) or err)
    return history, running, None


def run(method, elastic, fluidModulus, step=1e3, timeFactor=0.5, steps=40000, readings=200, damping=0.2,
        servo="msflow", gain=1.0):
    """Mandel's test on the scene saved as 'mandel' (loaded first) with *method*: ``('msflow', settings)`` (the
    engine's attributes: mode, every) or ``('flowengine', preset)``. The fluid: Ew = *fluidModulus* with the
    porosity law (M_f = Ew / n; FlowEngine's K_f = Ew is the same law), the permeability that brings T to
    *timeFactor* after *steps* steps. Returns the history [(T, centre p / p0, mean p / p0)] with p0 Mandel's
    (:func:`msflow.mandel.initialPressure`), nu, nu_u, B, k, the engine's choice, and the wall time [s] of the
    DEM steps. *servo*: msflow's fluid-aware servo ('msflow') or the plain controller ('tsc') for msflow's runs
    (FlowEngine always runs on the plain controller: it adds its forces before it), *gain* the former's
    (:meth:`msflow.box_cell.BoxCell.fluid_servo`)."""
    kind, settings = method
    O.loadTmp("mandel")
    n = scene.porosity(scene.controller())
    stiffness = fluidModulus / n
    nu, _, g, bulk = elastic
    nuU, b = mandel.undrained(g, bulk, stiffness)
    k = permeability(elastic, stiffness, timeFactor, steps)
    reference = None
    if kind == "flowengine":
        reference = fc.conductivity(scene.controller(), settings)  # changes the scene
        O.loadTmp("mandel")
    tsc = scene.controller()
    scene.newton().damping = damping
    if kind == "msflow":
        probe, fluid = _attach_msflow(tsc, k, fluidModulus, settings, servo, gain)
    else:
        probe, fluid = _attach_flowengine(tsc, k, fluidModulus, settings, reference)
    O.run(1, True)
    a = 0.5 * width(tsc)
    c = mandel.coefficient(k / (RHO_W * G), g, nu, nuU)
    p0 = mandel.initialPressure(step, b, nuU)
    scene.loadStep(tsc, step)
    history, running, error = _follow(probe, fluid, c / a**2, p0, max(1, steps // readings), readings)
    chosen = f"{fluid.chosenMode}, every={fluid.chosenEvery}" if fluid is not None else "-"
    return dict(history=history, nu=nu, nuU=nuU, B=b, permeability=k, p0=p0, chosen=chosen, error=error,
                running=running, dt=O.dt, halfWidth=a, porosity=n)

