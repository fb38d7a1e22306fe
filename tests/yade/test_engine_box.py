"""MeasurementSphereFlowEngine on a box of 500 balls between six walls (issue 3's physics tests).

The box is the paper's loose protocol (friction 0.6 while compacting, 10 mm balls, 20 kPa) with 500 balls
instead of 185; ``prepare`` keeps the cell's proportions (about 0.054 x 0.174 x 0.055 m, y the long axis).
It is built once for the module and reloaded for each test. Every test starts from the balls at rest: a
loose packing has about 80 rattlers (balls without contacts) that YADE's force-proportional damping never
stops, and their free flight through the measurement spheres is read as strain (doc/method.md, section 7).
"""
import math

import numpy as np
import pytest
from yade import O

from msflow import engine_state, specimen
from msflow.paper import PAPER_FLUID_MODULUS
from engine_scene import add_engine, hold_rattlers, isotropic_step

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")
EW = PAPER_FLUID_MODULUS
K, RHO, G = 1e-3, 1000.0, 9.81  # permeability [m/s], fluid density, gravity: c = K EW / (RHO G) ~ 0.64 m2/s
TMP = "msflow-engine-box-tests"


@pytest.fixture(scope="module")
def box():
    spec = specimen.prepare("box", "loose", seed=1, n_balls=500, scale=2.0)
    for i in spec.ball_ids:
        O.bodies[i].state.vel = O.bodies[i].state.angVel = (0, 0, 0)
    O.saveTmp(TMP)
    return spec


@pytest.fixture
def scene(box):
    O.loadTmp(TMP)
    return box




def ball_volume(spec):
    return sum(4 / 3 * math.pi * O.bodies[i].shape.radius ** 3 for i in spec.ball_ids)


def oedometric(cell):
    """Lateral (x, z) walls held still (strain control at rate 0), platens (y) under stress control."""
    tsc = cell.controller()
    tsc.stressMask = 2
    tsc.goal1 = tsc.goal3 = 0.0
    return tsc


def terzaghi_mean(T):
    """Mean excess pressure over its initial value, one drained face, time factor T = c_v t / H^2."""
    return sum(2 / m**2 * math.exp(-m * m * T) for m in (math.pi * (2 * j + 1) / 2 for j in range(200)))


# -- 1. closed and undrained: the mean pore pressure follows the box's volume ----------------------------------
@pytest.mark.parametrize("kw", [dict(mode="lumped"), dict(mode="undrained"), dict(mode="coupled"),
                                dict(mode="coupled", every=5)], ids=["lumped", "undrained", "coupled", "coupled-every5"])
def test_isotropic_compression_at_constant_strain_rate_gives_ew_times_the_box_strain(scene, kw):
    # All six walls move in at a strain rate of 0.1/s per axis (strain control): after 4,000 steps the box
    # has lost 0.27% of its volume, Ew x that is 17 kPa. Closed and undrained: u = -Ew eps_v.
    cell = scene.cell
    tsc = cell.controller()
    tsc.stressMask = 0
    tsc.goal1 = tsc.goal2 = tsc.goal3 = 0.0
    fluid = add_engine(**kw)
    O.run(1, True)
    v0 = cell.volume()
    tsc.goal1 = tsc.goal2 = tsc.goal3 = -0.1
    ratios = []
    for _ in range(4):
        O.run(1000, True)
        strain = (cell.volume() - v0) / v0
        ratios.append(fluid.meanPressure() / (-EW * strain))
    assert strain < -2e-3
    assert ratios == pytest.approx([1.0] * 4, rel=0.10)


# -- 1b. closed and dilated past the cavitation floor: the fluid holds the floor ---------------------------------
@pytest.mark.parametrize("mode", ["lumped", "undrained", "coupled"])
def test_a_dilated_closed_box_cavitates_at_the_floor_and_no_sphere_goes_below(scene, mode):
    # The walls move out at 0.1/s per axis: after 4,000 steps the box has gained 0.27 % of its volume, which
    # would pull a free fluid to -17 kPa. Water that cavitates at 0 absolute under a back pressure of 5 kPa
    # stops at -5 kPa, every sphere of it (up to a few interior spheres that the skeleton compressed).
    cell = scene.cell
    tsc = cell.controller()
    tsc.stressMask = 0
    tsc.goal1 = tsc.goal2 = tsc.goal3 = 0.0
    fluid = add_engine(mode=mode, cavitationPressure=0.0, backPressure=5e3)
    O.run(1, True)
    v0 = cell.volume()
    tsc.goal1 = tsc.goal2 = tsc.goal3 = 0.1
    O.run(4000, True)
    assert (cell.volume() - v0) / v0 > 2e-3
    u = fluid.pressures()[scene.ball_ids]
    assert u.min() >= -5e3 - 1e-9
    assert fluid.meanPressure() == pytest.approx(-5e3, rel=0.02)
    if mode != "lumped":
        assert fluid.diagnostics()["cavitatedSpheres"] > 0.9 * len(scene.ball_ids)
        vapour = fluid._core.vapour().copy()
        saved = engine_state.encode(fluid)  # the vapour is state: saved with the scene, as the pressures are
        fluid._core.setVapour(np.zeros(len(vapour)))
        engine_state.apply(fluid, saved)
        assert vapour.max() > 5e3 and np.array_equal(fluid._core.vapour(), vapour)


def test_cavitation_needs_the_back_pressure(scene):
    fluid = add_engine(mode="coupled", cavitationPressure=0.0)
    with pytest.raises(RuntimeError):
        O.run(1, True)
    assert isinstance(fluid.lastError, ValueError) and "backPressure" in str(fluid.lastError)


# -- 2. one drained wall: Terzaghi's consolidation of the free skeleton ----------------------------------------
def test_drained_top_wall_consolidates_the_free_skeleton_as_terzaghi_says(scene):
    # Terzaghi's problem: laterally confined (x, z walls held), a total stress step dsig on the platens held
    # from t = 0, drained at the top, closed elsewhere. The initial state is the step's equilibrium with the
    # fluid carrying it all: u0 = dsig with the skeleton's stress unchanged. The pressure then decays with
    # c_v = k / (rho_w g (1/Ew + 1/M)), M the skeleton's constrained modulus, measured on this box by the
    # same step drained. The mean excess pressure halves at T_v = 0.197.
    cell = scene.cell
    dsig = 1e4  # u0: well above the ~300 Pa of pressure noise the balls' non-affine motion makes (doc/method.md)
    tsc = oedometric(cell)
    h0 = cell.height()
    tsc.goal2 -= dsig
    O.run(5000, True)
    modulus = dsig / ((h0 - cell.height()) / h0)
    cv = K / (RHO * G * (1 / EW + 1 / modulus))
    print(f"\nconstrained modulus M {modulus:.3g} Pa (Ew/M = {EW / modulus:.4f}); c_v {cv:.4g} m2/s")

    O.loadTmp(TMP)
    tsc = oedometric(cell)
    fluid = add_engine(mode="coupled", drainedWalls=[cell.top_id], every=5)
    O.run(1, True)
    fluid.setPressures(dsig)
    tsc.goal2 -= dsig
    height, t0 = cell.height(), O.time
    scale = height**2 / cv
    half, samples = None, {}
    checks = [0.1, 0.2, 0.4]
    while O.time - t0 < 0.45 * scale:
        O.run(50, True)
        T, u = (O.time - t0) / scale, fluid.meanPressure() / dsig
        if half is None and u < 0.5:
            half = (O.time - t0) / scale
        for Tc in checks:
            if Tc not in samples and T >= Tc:
                samples[Tc] = (T, u)
    print(f"t50 {half / 0.197:.3f} x 0.197 H^2/c_v; u/u0 (Terzaghi) "
          + ", ".join(f"T {T:.3f}: {u:.3f} ({terzaghi_mean(T):.3f})" for T, u in samples.values()))
    assert half / 0.197 == pytest.approx(1.0, rel=0.20)
    for T, u in samples.values():
        assert abs(u - terzaghi_mean(T)) < 0.05


# -- 3. Skempton's B with the porosity law ---------------------------------------------------------------------


def test_skempton_b_of_the_porosity_law(box):
    # u = (Ew / n) eps_v: B = du/dsigma = 1 / (1 + n K_skel / Ew), n the box's porosity, K_skel measured on
    # this very box by the same isotropic step drained. The rattlers are held in both steps.
    O.loadTmp(TMP)
    n = 1 - ball_volume(box) / box.cell.volume()
    rattlers = hold_rattlers(box)
    strain, _ = isotropic_step(box.cell)
    k_skel = 2000.0 / strain
    O.loadTmp(TMP)
    hold_rattlers(box)
    _, u = isotropic_step(box.cell, dict(mode="coupled", pressureLaw="porosity"))
    expected = 1 / (1 + n * k_skel / EW)
    print(f"\n{len(rattlers)} rattlers held; n {n:.3f}, K_skel {k_skel:.3g} Pa: B {u / 2000:.4f}, expected {expected:.4f} "
          f"({u / 2000 / expected:.3f} x)")
    assert u / 2000.0 == pytest.approx(expected, rel=0.10)
