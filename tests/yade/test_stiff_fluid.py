"""A stiff pore fluid against the DEM (issue 12): the walls' servo that counts it, the DEM step it asks for,
and the guard that stops a run whose pressures left the scene's stresses."""
import math
import re

import numpy as np
import pytest
from yade import O

from engine_scene import add_engine, hold_rattlers, loose_box_fixtures
from msflow import coupling_spectrum, divergence, fluid_stiffness, specimen
from msflow.paper import PAPER_FLUID_MODULUS

WATER = 2.2e9
TMP = "stiff-fluid"
DENSE = "stiff-fluid-dense"


box, scene = loose_box_fixtures(TMP)


def shear(cell, steps, chunk=250):
    """Shear at 0.01 m/s; the largest relative distance of either side wall pair's stress from the target."""
    cell.start_shear(0.01)
    worst = 0.0
    for _ in range(steps // chunk):
        O.run(chunk, True)
        s = cell.wall_stresses()
        worst = max(worst, abs(s["x"] / cell.target - 1), abs(s["z"] / cell.target - 1))
    return worst


def test_msflows_servo_holds_the_box_at_waters_modulus_and_the_plain_controller_is_stopped(scene):
    # Closed, coupled, Ew = 2.2 GPa (350 x the paper's): the fluid is a spring of ~0.3 x the side walls'
    # contacts, which the TriaxialStressController does not count. msflow's servo solves the walls and the
    # fluid together (msflow.wall_servo); measured worst deviation 1.3 % over 10,000 steps.
    cell = scene.cell
    fluid = add_engine(fluidModulus=WATER, mode="coupled")
    cell.fluid_servo()
    worst = shear(cell, 3000)
    u = fluid.pressures()[scene.ball_ids]
    print(f"\nwater, msflow's servo: worst lateral deviation {worst:.4f}, mean u {fluid.meanPressure():.0f} Pa")
    assert worst < 0.05
    assert np.isfinite(u).all() and fluid.lastError is None
    O.loadTmp(TMP)
    fluid = add_engine(fluidModulus=WATER, mode="coupled")
    scene.cell.start_shear(0.01)
    with pytest.raises(RuntimeError):
        O.run(10, True)
    assert "servoLimit" in str(fluid.lastError) and fluid.updates == 0


def test_a_dem_step_above_the_critical_step_of_contacts_and_fluid_stops_with_a_clear_error(scene):
    # Ew 1e13 Pa: the fluid's spring on a ball, Ew (pi r^2)^2 / V_sphere, dwarfs its contacts'.
    modulus = 1e13
    fluid = add_engine(fluidModulus=modulus, mode="coupled", servoLimit=0.0)
    with pytest.raises(RuntimeError):
        O.run(1, True)
    message = str(fluid.lastError)
    assert "critical step" in message and "O.dt" in message
    # The bound, by hand: min over balls of sqrt(2 m / (K_c + k_f)), K_c the contacts' stiffness along the
    # stiffest axis (sum kn n_axis^2), k_f = Ew (pi r^2)^2 / (4/3 pi rho^3) with rho = 2 r (equal balls).
    ids = scene.ball_ids
    row = {i: k for k, i in enumerate(ids)}
    kc = np.zeros((len(ids), 3))
    for i in O.interactions:
        if i.isReal:
            n = np.array(tuple(i.geom.normal))
            for b in (i.id1, i.id2):
                if b in row:
                    kc[row[b]] += i.phys.kn * n * n
    r = np.array([O.bodies[i].shape.radius for i in ids])
    m = np.array([O.bodies[i].state.mass for i in ids])
    kf = modulus * (math.pi * r**2) ** 2 / (4 / 3 * math.pi * (2 * r) ** 3)
    expected = float(np.min(np.sqrt(2 * m / (kc.max(axis=1) + kf))))
    stated = float(re.search(r"exceeds ([0-9.e+-]+) s", message).group(1))
    assert stated == pytest.approx(expected, rel=2e-3)  # (printed to 3 digits)
    # As the message advises, O.dt below the bound: the check passes (the balls and walls held still, so that
    # a fluid this stiff has no strain to turn into pressure).
    for i in ids:
        O.bodies[i].state.blockedDOFs = "xyzXYZ"
        O.bodies[i].state.vel = O.bodies[i].state.angVel = (0, 0, 0)
    tsc = scene.cell.controller()
    tsc.stressMask, tsc.goal1, tsc.goal2, tsc.goal3 = 0, 0.0, 0.0, 0.0
    O.dt = 0.5 * expected
    # After its first update the engine measures the fluid's stiffness on the core (collective motions of
    # neighbours, several times one ball's own spring) and stops again: the bound, by hand, from the dense
    # fluid matrix's largest eigenvalue (msflow.coupling_spectrum) and the contacts' 2 K_c / m.
    with pytest.raises(RuntimeError):
        O.run(5, True)
    message = str(fluid.lastError)
    assert "measured on its update" in message and fluid.updates == 0
    with pytest.raises(RuntimeError):  # and stops again, O.dt unchanged
        O.run(5, True)
    dense = float(np.abs(coupling_spectrum.eigenvalues(
        coupling_spectrum.fluidMatrix(fluid._core.fluidStiffnessProduct, len(ids)), m)).max())
    measured = 2 / math.sqrt(np.max(2 * kc.max(axis=1) / m) + dense)
    stated = float(re.search(r"exceeds ([0-9.e+-]+) s", message).group(1))
    assert measured < 0.5 * expected
    assert stated == pytest.approx(measured, rel=0.02)  # power iteration, from below, within 2 %
    O.dt = 0.5 * measured
    O.run(5, True)
    assert fluid.updates >= 1 and fluid.lastError is None


def test_pressures_far_beyond_the_walls_stresses_stop_the_run_naming_the_likely_cause(scene):
    fluid = add_engine(mode="coupled")
    O.run(5, True)
    confining = scene.cell.target
    fluid.setPressures(3 * confining)  # a sound run can scatter this far: it goes on
    O.run(fluid.chosenEvery, True)
    assert fluid.lastError is None
    fluid.setPressures(1e3 * confining)  # 20 MPa in a box at 20 kPa: a diverging run's pressures
    with pytest.raises(RuntimeError):  # YADE reports it as 'PyRunner error.'; lastError keeps what it was
        O.run(fluid.chosenEvery, True)
    assert isinstance(fluid.lastError, FloatingPointError)
    message = str(fluid.lastError)
    assert "diverged" in message and "Likely cause" in message
    limit = float(re.search(r"beyond ([0-9.e+-]+) Pa", message).group(1))
    # the bound: FACTOR x the larger of the walls' contact stress (about the 20 kPa the servo holds) and the
    # mean pressure, counted up to 0.1 Ew
    assert limit == pytest.approx(divergence.FACTOR * 0.1 * fluid.fluidModulus, rel=1e-3)


def test_the_interval_follows_the_damping_and_is_rechosen_when_it_changes(scene):
    fluid = add_engine(mode="coupled")
    O.run(1, True)
    newton = [e for e in O.engines if e.label == "newton"][0]
    masses = np.array([O.bodies[i].state.mass for i in scene.ball_ids])
    k = fluid_stiffness.ballStiffness(fluid.fluidModulus, [O.bodies[i].shape.radius for i in scene.ball_ids],
                                      fluid._core.sphereRadii())
    assert fluid.chosenEvery == fluid_stiffness.stableEvery(masses, k, O.dt, newton.damping)
    lam = fluid_stiffness.largestEigenvalue(fluid._core.fluidStiffnessProduct, masses)
    assert fluid._checks.fluidEigenvalue == pytest.approx(lam)  # measured after the first update, for the DEM step
    assert lam > 3 * np.max(k / masses)  # the collective mode, several times one ball's own spring
    assert not fluid._core.wallImages  # damped: the walls' foot points, as every figure of doc/ was measured
    newton.damping = 0.0
    O.run(fluid.chosenEvery + 1, True)
    assert fluid.chosenEvery == 1  # undamped: the pore forces are updated with the contacts'
    assert fluid._core.wallImages  # and the walls' fits are two-sided


def isotropic_step(scene, fluid_kw=None, dsig=2000.0, steps=30000):
    """A dsig step on all six walls, which msflow's servo moves; rattlers held (see engine_scene.hold_rattlers).
    Returns the box's volumetric strain and the mean pore pressure."""
    hold_rattlers(scene)
    cell = scene.cell
    fluid = add_engine(**fluid_kw) if fluid_kw is not None else None
    cell.fluid_servo()
    O.run(1, True)
    v0 = cell.volume()
    tsc = cell.controller()
    tsc.goal1 = tsc.goal2 = tsc.goal3 = tsc.goal1 - dsig
    O.run(steps, True)
    return (v0 - cell.volume()) / v0, fluid.meanPressure() if fluid else 0.0


@pytest.fixture(scope="module")
def dense_box():
    """The paper's dense specimen in the box cell (seed 1), kept in memory as DENSE."""
    spec = specimen.prepare("box", "dense", seed=1)
    O.saveTmp(DENSE)
    return spec


@pytest.mark.parametrize("modulus", [PAPER_FLUID_MODULUS, WATER])
def test_skempton_b_at_the_papers_and_waters_modulus(dense_box, modulus):
    # B = du / dsigma = 1 / (1 + K_skel / Ew) (paper law), K_skel measured by the same step dry on this box.
    # On the dense box. Not on the loose one: there, at water's modulus, a strain of 1e-7 is 220 Pa, and the
    # loose skeleton's creep under the step sets B, which then depended on the tests run before it in this
    # file (doc/method.md section 10, item 6).
    O.loadTmp(DENSE)
    strain, _ = isotropic_step(dense_box)
    k_skel = 2000.0 / strain
    O.loadTmp(DENSE)
    _, u = isotropic_step(dense_box, dict(fluidModulus=modulus, mode="coupled"))
    expected = 1 / (1 + k_skel / modulus)
    print(f"\nEw {modulus:.3g} Pa: K_skel {k_skel:.3g} Pa, B {u / 2000:.4f}, expected {expected:.4f}")
    assert u / 2000.0 == pytest.approx(expected, rel=0.05)
