"""One consolidation of :mod:`msflow.oedometer_scene`'s column against Terzaghi, as
``scripts/consolidation_check.py`` and the tests run it.

The column is taken as it is in the scene: a load step of *step* on its top wall, which the fluid drains
through and the servo holds at the controller's goal (msflow's fluid-aware servo, or ``servo='tsc'`` the
plain :yref:`TriaxialStressController`); every other wall is held and closed. The permeability is such that
the time factor T_v = c_v t / H^2 reaches *timeFactor* after *steps* DEM steps, with Terzaghi's
c_v = k / (rho_w g (1/M + 1/M_f)), M the skeleton's constrained modulus (measured dry by
:func:`msflow.oedometer_scene.constrainedModulus`) and M_f the fluid's (Ew / n for the porosity law). The
result records the bottom tenth's pressure over u0 = M_f / (M_f + M) x step at the time factors of *checks*,
the largest pressure anywhere after T_v 0.01 over the step, the largest rise of the bottom's pressure over
the step (a pressure that decays as Terzaghi's never rises), and the settlement over the dry step's
(step / M; below 1 the loaded column is stiffer than the dry step measured, and consolidates faster).
"""
import math
import time

import numpy as np
from yade import O
from yade.wrapper import NewtonIntegrator

from . import engine_list, oedometer_scene as scene, terzaghi
from .engine import MeasurementSphereFlowEngine

CHECKS = (0.2, 0.5, 1.0, 2.0)


def insert(fluid, damping=None):
    """The engine just before NewtonIntegrator; *damping*, if given, set on the integrator."""
    if damping is not None:
        scene.newton().damping = damping
    engine_list.insert_before(fluid, NewtonIntegrator)


def _lowerDt(fluid, permeability):
    """Run the first steps of the inserted engine *fluid*, lowering O.dt to half the engine's critical step while
    it is above that, and setting the engine's permeability again for the new O.dt (*permeability* gives it)."""
    # A fluid stiff enough to need a shorter DEM step than the column's: YADE's usual half of the critical step
    # the engine names, and the permeability that reaches the time factor in as many steps. The engine names a
    # first bound from each ball's own spring and, after its first update, the measured one (lower): a step
    # above half of either is lowered, so that the run keeps YADE's margin on the measured bound too.
    for _ in range(3):
        try:
            O.run(1, True)
        except RuntimeError:
            if not fluid._checks.stableDt or O.dt <= fluid._checks.stableDt:
                raise  # not the DEM-step check
        critical = fluid._checks.stableDt
        if not critical or fluid.updates and O.dt <= 0.5 * critical * (1 + 1e-9):
            break
        O.dt = 0.5 * critical
        fluid.permeability = permeability()


class Probe(object):
    """What a consolidation reads of msflow's engine *fluid* on the column of *tsc*: the bottom tenth's pressure,
    the mean pressure and the largest pressure anywhere [Pa]. Another engine's probe gives the same three."""

    def __init__(self, fluid, tsc):
        self.fluid, self.tsc = fluid, tsc

    def bottom(self):
        return scene.slab(self.fluid, self.tsc)[0]

    def mean(self):
        return self.fluid.meanPressure()

    def largest(self):
        return float(np.nanmax(np.abs(self.fluid.pressures())))

    def error(self, err):
        return str(self.fluid.lastError or err)


def _consolidate(probe, tsc, timeFactorAt, timeFactor, chunk, step, u0, checks):
    """Run the loaded column in runs of *chunk* steps until the time factor, *timeFactorAt* (the time since the
    load step), reaches *timeFactor*: (*samples*, *peak*, *rise*, *error*, *history*, *running*) as :func:`run`
    returns them (the pressures over the load *step*, the bottom's over the initial excess pressure *u0*;
    *history* a list of (T_v, bottom u, mean u, column height) after each chunk; *running* the wall time [s]
    spent in the DEM steps, without the probe's readings)."""
    t0 = O.time
    samples, peak, previous, rise, error, history, running = {}, 0.0, math.inf, 0.0, None, [], 0.0
    try:
        while timeFactorAt(O.time - t0) < timeFactor:
            clock = time.time()
            O.run(chunk, True)
            running += time.time() - clock
            T = timeFactorAt(O.time - t0)
            u = probe.bottom()
            history.append((T, u, probe.mean(), scene.height(tsc)))
            if T > 0.01:
                peak = max(peak, probe.largest() / step)
                rise = max(rise, (u - previous) / step)
                previous = min(previous, u)
            for c in checks:
                if c not in samples and T >= c:
                    samples[c] = u / u0
    except Exception as err:  # the run stopped: report it
        error = probe.error(err)
    return samples, peak, rise, error, history, running


def run(modulus, fluidModulus, damping, step=1e3, steps=40000, timeFactor=2.0, law="porosity", mode="auto", every=0,
        servo="msflow", checks=CHECKS, readings=400, **engine):
    """Consolidate the column in the scene; a dict: *samples* {T_v: bottom u / u0}, *exact* {T_v: Terzaghi's},
    *peak*, *rise*, *settlement*, *mode*, *every*, *wallImages* (as the engine chose), *dt* (O.dt, lowered to
    half the engine's critical step, as measured after its first update, when it was above that), *error*
    (the engine's message if the run stopped, else None), *history* (T_v, bottom u, mean u, height) after
    each of *readings* equal parts of the run, *h0* (the height at the load step), *seconds* and *running* (the
    wall time, and the part of it in the DEM steps). *engine* takes any other attribute of the engine."""
    tsc = scene.controller()
    n = scene.porosity(tsc)
    stiffness = fluidModulus / n if law == "porosity" else fluidModulus
    h = scene.height(tsc)
    u0 = terzaghi.initialRatio(modulus, stiffness) * step

    def permeability():  # T_v = timeFactor after *steps* steps of the current O.dt
        return timeFactor * h * h / (steps * O.dt) * 1000 * 9.81 * (1 / modulus + 1 / stiffness)

    fluid = MeasurementSphereFlowEngine(label="fluid", verbose=False, mode=mode, every=every, pressureLaw=law,
                                        fluidModulus=fluidModulus, permeability=permeability(),
                                        drainedWalls=[tsc.wall_top_id], **engine)
    insert(fluid, damping)
    if servo == "msflow":
        scene.cell(tsc).fluid_servo()
    _lowerDt(fluid, permeability)
    result = loadAndConsolidate(Probe(fluid, tsc), tsc, h, modulus, step, steps, timeFactor, u0, checks, readings)
    result.update(mode=fluid.chosenMode, every=fluid.chosenEvery, wallImages=fluid._wallImages())
    return result


def loadAndConsolidate(probe, tsc, h, modulus, step, steps, timeFactor, u0, checks, readings):
    """The load *step* on the column of *tsc* with its fluid engine in place, then its consolidation to
    *timeFactor*, which the permeability set for a column of height *h* to reach after *steps* steps of the
    current O.dt, read by *probe*: the dict of :func:`run` without the engine's own keys (mode, every,
    wallImages)."""
    cv = timeFactor * h * h / (steps * O.dt)
    h0 = scene.height(tsc)
    scene.loadStep(tsc, step)
    clock = time.time()
    samples, peak, rise, error, history, running = _consolidate(probe, tsc, lambda t: t * cv / h**2, timeFactor,
                                                                max(1, steps // readings), step, u0, checks)
    settlement = (h0 - scene.height(tsc)) / h0 / (step / modulus) if not error else math.nan
    return dict(samples=samples, exact={c: terzaghi.slabPressure(0.9, 1.0, c) for c in checks}, peak=peak, rise=rise,
                settlement=settlement, u0=u0, dt=O.dt, error=error, history=history, h0=h0,
                seconds=time.time() - clock, running=running)


def closedLoadStep(modulus, fluidModulus, steps, measured=True, step=1e3, damping=0.2, chunk=250):
    """A load *step* [Pa] on the column in the scene closed on every side, its top on msflow's servo (counting
    the walls' own fluid springs if *measured*, else the cell's, :meth:`msflow.box_cell.BoxCell.fluid_servo`), no
    Darcy flow, porosity law, coupled every=1: undrained, the mean pressure must settle at M_f / (M_f + M) x step
    (*theory*; M_f = Ew / n, *modulus* the skeleton's M). A dict: *means* (the mean pressure's rise after each
    *chunk* steps [Pa]), *topErrors* (the top wall's total stress over its goal, minus 1), *theory*, *stopped* (the
    engine's message if it stopped the run, else None)."""
    tsc = scene.controller()
    fluid = MeasurementSphereFlowEngine(label="fluid", verbose=False, mode="coupled", every=1, pressureLaw="porosity",
                                        fluidModulus=fluidModulus, permeability=0.0)
    insert(fluid, damping)
    cell = scene.cell(tsc)
    cell.fluid_servo(measured=measured)
    O.run(200, True)
    theory = terzaghi.initialRatio(modulus, fluidModulus / scene.porosity(tsc)) * step
    u0, goal = fluid.meanPressure(), -tsc.goal2 + step
    scene.loadStep(tsc, step)
    means, errors, stopped = [], [], None
    try:
        for _ in range(steps // chunk):
            O.run(chunk, True)
            means.append(fluid.meanPressure() - u0)
            errors.append(cell.wall_stresses()["top"] / goal - 1)
    except (FloatingPointError, RuntimeError) as err:
        stopped = f"stopped after {len(means) * chunk} steps: {fluid.lastError or err}"
    return dict(means=means, topErrors=errors, theory=theory, stopped=stopped)


def frozen(fluidModulus, steps=40000, law="porosity", start=1e3, checks=(0.2, 0.5, 1.0), **engine):
    """Darcy's part alone: the balls and walls of the column in the scene held still, every sphere at *start*
    [Pa], the top wall drained; {T_v: bottom u / start} and Terzaghi's, with c_v = k M_f / (rho_w g) (a
    skeleton that does not deform) and the permeability such that T_v 2 comes after *steps* DEM steps as in
    :func:`run`. The scene is changed: load it again afterwards."""
    tsc = scene.controller()
    for b in O.bodies:
        b.state.blockedDOFs = "xyzXYZ"
        b.state.vel = (0, 0, 0)
    tsc.dead = True
    stiffness = fluidModulus / scene.porosity(tsc) if law == "porosity" else fluidModulus
    h = scene.height(tsc)
    cv = 2.0 * h * h / (steps * O.dt)
    fluid = MeasurementSphereFlowEngine(label="fluid", verbose=False, mode="coupled", every=1, pressureLaw=law,
                                        fluidModulus=fluidModulus, permeability=cv * 1000 * 9.81 / stiffness,
                                        drainedWalls=[tsc.wall_top_id], **engine)
    insert(fluid)
    O.run(1, True)
    fluid.setPressures(np.full(len(fluid.pressures()), start))
    t0, samples = O.time, {}
    for c in checks:
        while (O.time - t0) * cv / h**2 < c:
            O.run(100, True)
        samples[c] = scene.slab(fluid, tsc)[0] / start
    return dict(samples=samples, exact={c: terzaghi.slabPressure(0.9, 1.0, c) for c in checks})
