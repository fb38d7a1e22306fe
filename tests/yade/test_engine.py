"""MeasurementSphereFlowEngine inside YADE: drainage, wall forces, scene changes, bad attributes, save and reload. The scene is the paper's loose specimen in the box cell (185 balls of
10 mm between six walls at 20 kPa), prepared once and reloaded for each test."""
import math
import os
import warnings

import numpy as np
import pytest
from yade import O, utils
from yade.wrapper import ForceResetter, NewtonIntegrator, PyRunner

from msflow import MeasurementSphereFlowEngine
from msflow.paper import PAPER_FLUID_MODULUS
from engine_scene import add_engine, hold_rattlers, isotropic_step, saved_loose_box

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")
EW = PAPER_FLUID_MODULUS


@pytest.fixture(scope="module")
def box():
    return saved_loose_box("msflow-engine-tests")


@pytest.fixture
def scene(box):
    O.loadTmp("msflow-engine-tests")
    return box




def hold_walls(cell, rate=0.0):
    """Walls under strain control: all three axes at ``rate`` (negative compresses)."""
    tsc = cell.controller()
    tsc.stressMask = 0
    tsc.goal1 = tsc.goal2 = tsc.goal3 = rate
    return tsc


def hold_balls(scene):
    """Hold the skeleton at rest: no ball moves, so only the fluid changes."""
    for i in scene.ball_ids:
        O.bodies[i].state.blockedDOFs = "xyzXYZ"
        O.bodies[i].state.vel = O.bodies[i].state.angVel = (0, 0, 0)


def face_areas(cell):
    lo, hi = cell.bounds()
    e = hi - lo
    return np.array([e[1] * e[2], e[1] * e[2], e[0] * e[2], e[0] * e[2], e[0] * e[1], e[0] * e[1]])


@pytest.mark.parametrize("scheme", ["explicit", "implicit"])
def test_drained_top_wall_lets_the_pressure_decay_on_the_darcy_time_scale(scene, scheme):
    # Darcy's law alone: the skeleton is held at rest (a free skeleton also deforms under the seepage
    # forces, which is Biot's problem, not Terzaghi's with a rigid skeleton). Either Darcy scheme.
    cell = scene.cell
    hold_walls(cell)
    hold_balls(scene)
    fluid = add_engine(mode="coupled", drainedWalls=[cell.top_id], every=5, darcyScheme=scheme)
    O.run(1, True)
    u0 = 1000.0
    fluid.setPressures(u0)
    height = cell.height()
    c = 1e-3 * EW / (1000.0 * 9.81)
    t0, half = O.time, None
    while O.time - t0 < 3 * height**2 / c:
        O.run(20, True)
        if fluid.meanPressure() < 0.5 * u0:
            half = O.time - t0
            break
    # Terzaghi, drained at the top, closed at the bottom: the mean excess pressure halves at T = 0.197.
    assert half is not None
    assert half / (0.197 * height**2 / c) == pytest.approx(1.0, rel=0.20)


def test_the_wall_layer_is_the_balls_whose_spheres_cut_the_walls(scene):
    cell = scene.cell
    hold_walls(cell)
    fluid = add_engine(mode="coupled", drainedWalls=[cell.top_id], every=1)
    O.run(1, True)
    top = O.bodies[cell.top_id].state.pos[1] - 0.5 * cell.thickness  # the wall's inner face
    reach = {i: top - O.bodies[i].state.pos[1] for i in scene.ball_ids}
    # a sphere of radius 2 r cuts the face when its ball's centre lies within 2 r of it (equal balls of r)
    r = O.bodies[scene.ball_ids[0]].shape.radius
    expected = sorted(i for i, d in reach.items() if d < 2 * r)
    layer = fluid.wallLayer()
    assert list(layer) == expected and 0 < len(layer) < len(scene.ball_ids)
    both = fluid.wallLayer([cell.top_id, cell.bottom_id])
    assert set(layer) < set(both)
    with pytest.raises(ValueError, match="not walls the engine sees"):
        fluid.wallLayer([scene.ball_ids[0]])


def test_a_diverging_sphere_in_a_drained_layer_is_named_until_the_gap_drains(scene):
    cell = scene.cell
    hold_walls(cell)
    newton = next(e for e in O.engines if isinstance(e, NewtonIntegrator))
    newton.damping = 0.2  # below 0.5: wall images
    fluid = add_engine(mode="coupled", drainedWalls=[cell.top_id], every=1)
    O.run(1, True)
    at, away = int(fluid.wallLayer()[0]), next(i for i in scene.ball_ids if i not in set(fluid.wallLayer()))
    assert "cuts a drained wall" in fluid._checks.likelyCauses(fluid, at)[0]
    assert not any("drained wall" in c for c in fluid._checks.likelyCauses(fluid, away))
    fluid.drainedGap = True
    O.run(1, True)
    assert fluid._core.drainedGap  # the core fits with it from this update on
    assert not any("drained wall" in c for c in fluid._checks.likelyCauses(fluid, at))


def test_uniform_pressure_puts_u_times_area_on_every_wall(scene):
    cell = scene.cell
    hold_walls(cell)
    fluid = add_engine(mode="undrained", every=1)
    O.run(1, True)
    fluid.setPressures(2e4)
    O.run(1, True)
    forces = np.array([np.linalg.norm(fluid.wallForce(i)) for i in cell.wall_ids])
    assert forces / (2e4 * face_areas(cell)) == pytest.approx(np.ones(6), rel=0.05)
    # and the permanent forces YADE applies are the engine's
    assert np.linalg.norm(np.array(O.forces.f(cell.top_id))) > 0


def test_per_ball_queries_follow_every_change_of_the_fluid(scene):
    """pressure(id) and volumetricStrain(id) read an array kept between changes: it must not outlive one."""
    fluid = add_engine(mode="coupled", every=1)
    O.run(3, True)
    ball = scene.ball_ids[7]
    assert fluid.pressure(ball) == fluid.pressures()[ball]
    fluid.setPressures(1234.5)
    assert fluid.pressure(ball) == 1234.5 and fluid.pressures()[ball] == 1234.5
    strain = fluid.volumetricStrain(ball)
    O.run(1, True)
    assert fluid.pressure(ball) != 1234.5 and fluid.pressure(ball) == fluid.pressures()[ball]
    assert fluid.volumetricStrain(ball) != strain
    p = fluid.pressures()
    p[ball] = -1.0  # (the caller's copy)
    assert fluid.pressure(ball) != -1.0
    with pytest.raises(ValueError, match="not a ball"):
        fluid.pressure(scene.cell.top_id)


def test_bad_attribute_values_raise_value_error_naming_the_attribute():
    for name, value in [("fluidModulus", -1.0), ("permeability", float("nan")), ("mode", "drained"), ("every", -2),
                        ("forceModel", "exact"), ("sphereFactor", 0.5), ("drainedWalls", "top")]:
        with pytest.raises(ValueError, match=name):
            MeasurementSphereFlowEngine(**{name: value})
    fluid = MeasurementSphereFlowEngine()
    with pytest.raises(ValueError, match="permeability"):
        fluid.permeability = -1


def test_erased_and_appended_bodies_trigger_a_rescan(scene):
    cell = scene.cell
    hold_walls(cell)
    fluid = add_engine(mode="coupled", every=1)
    O.run(5, True)
    n = fluid.diagnostics()["balls"]
    O.bodies.erase(scene.ball_ids[0])
    O.run(5, True)
    assert fluid.diagnostics()["balls"] == n - 1
    lo, hi = cell.bounds()
    new = O.bodies.append(utils.sphere(tuple(0.5 * (lo + hi)), 0.001))  # small enough to fit in a pore
    O.run(5, True)
    assert fluid.diagnostics()["balls"] == n
    assert math.isfinite(fluid.pressure(new))
    assert np.all(np.isfinite(fluid.pressures()[scene.ball_ids[1:]]))


def test_zero_balls_and_a_lonely_ball_are_defined():
    O.reset()
    O.bodies.append(utils.aabbWalls([(0, 0, 0), (0.1, 0.1, 0.1)], thickness=0.0))
    fluid = MeasurementSphereFlowEngine(mode="coupled", every=1, verbose=False)
    O.engines = [ForceResetter(), fluid, NewtonIntegrator()]
    O.dt = 1e-5
    O.run(3, True)
    assert fluid.meanPressure() == 0.0
    lonely = O.bodies.append(utils.sphere((0.05, 0.05, 0.05), 0.005))
    O.run(3, True)
    assert fluid.pressure(lonely) == 0.0
    assert fluid.diagnostics()["degenerateSpheres"] == 1


def test_a_cloud_that_is_no_packing_yet_is_warned_of_at_the_first_update():
    O.reset()
    O.bodies.append(utils.aabbWalls([(0, 0, 0), (0.1, 0.1, 0.1)], thickness=0.0))
    for k in range(8):  # apart from each other and from the walls: no contact at all
        O.bodies.append(utils.sphere((0.02 + 0.02 * (k % 4), 0.03 + 0.04 * (k // 4), 0.05), 0.004))
    O.engines = [ForceResetter(), MeasurementSphereFlowEngine(mode="undrained", verbose=False), NewtonIntegrator()]
    O.dt = 1e-5
    with pytest.warns(RuntimeWarning, match=r"not a packing yet \(0 contacts per ball\)"):
        O.run(1, True)


def test_a_consolidated_box_is_not_warned_of(scene):
    add_engine(mode="undrained")
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        O.run(1, True)
    assert not [w for w in seen if "not a packing" in str(w.message)]


def test_save_and_reload_reproduce_the_next_100_steps(scene, tmp_path):
    cell = scene.cell
    hold_walls(cell, -0.02)
    fluid = add_engine(mode="coupled", every=1)
    O.run(50, True)
    path = str(tmp_path / "scene.yade.gz")
    fluid.saveScene(path)
    reference = []
    for _ in range(10):
        O.run(10, True)
        reference.append(fluid.pressures()[scene.ball_ids])
    O.load(path)
    replay = []
    for chunk in range(10):
        if chunk == 0:  # one step, then a change of O.engines at the prompt, as users do: it is kept
            O.run(1, True)
            O.engines = O.engines + [PyRunner(command="pass", label="mine")]
        O.run(10 - (chunk == 0), True)
        replay.append(O.engines[[e.label for e in O.engines].index("fluid")].pressures()[scene.ball_ids])
    assert type(O.engines[[e.label for e in O.engines].index("fluid")]) is MeasurementSphereFlowEngine
    assert "mine" in [e.label for e in O.engines]
    np.testing.assert_allclose(np.array(replay), np.array(reference), rtol=1e-9, atol=1e-9 * EW * 1e-3)
    os.remove(path)


def test_a_reloaded_auto_run_keeps_its_model_and_pressures(scene, tmp_path):
    # k = 1e-7 m/s under this compression: a drainage number far above lumpedBelow, so auto models the
    # fluid sphere by sphere. A reload that forgot the walls' last positions saw a standing cell at its first
    # judgement (drainage number 0) and switched to lumped, replacing the field by its mean, then on to
    # undrained (from lumped the switch has no margin), where the uninterrupted run stayed coupled.
    hold_walls(scene.cell, -0.02)
    fluid = add_engine(mode="auto", permeability=1e-7)
    O.run(50, True)
    assert fluid.chosenMode in ("coupled", "undrained")
    path = str(tmp_path / "auto.yade.gz")
    fluid.saveScene(path)
    O.run(100, True)
    reference, mode = fluid.pressures()[scene.ball_ids], fluid.chosenMode
    O.load(path)
    O.run(100, True)
    fluid = O.engines[[e.label for e in O.engines].index("fluid")]
    assert fluid.chosenMode == mode
    assert np.ptp(reference) > 0.1 * np.abs(reference).max()  # a field, not one lumped value
    np.testing.assert_allclose(fluid.pressures()[scene.ball_ids], reference, rtol=1e-9, atol=1e-9 * EW * 1e-3)
    os.remove(path)


def test_auto_picks_lumped_for_the_papers_shear_and_loads_walls_with_u_times_area(scene):
    # The paper's scene: c = k Ew / (rho_w g) ~ 0.64 m2/s evens pressures out over 0.1 m in ~0.02 s,
    # while the platen takes 0.1 s to strain the specimen by 1%: drainage number ~0.2.
    cell = scene.cell
    fluid = add_engine()
    cell.start_shear(0.01)
    O.run(4000, True)
    assert fluid.chosenMode == "lumped"
    assert 0 < fluid.drainageNumber < 1
    u = fluid.meanPressure()
    assert math.isfinite(u) and u != 0
    forces = np.array([np.linalg.norm(fluid.wallForce(i)) for i in cell.wall_ids])
    assert forces / (abs(u) * face_areas(cell)) == pytest.approx(np.ones(6), rel=0.02)




def test_skempton_b_of_the_lumped_cell_follows_the_papers_pressure_law(box):
    # Drained: the skeleton's bulk modulus on this very box; undrained (closed, one pressure): the share of
    # the load the fluid takes, B = du/dsigma = 1 / (1 + K_skel / Ew) for u = Ew eps_v. The rattlers are
    # held in both steps: free, they make the step's strain depend on the run's history (doc/method.md, 7).
    O.loadTmp("msflow-engine-tests")
    hold_rattlers(box)
    strain, _ = isotropic_step(box.cell)
    k_skel = 2000.0 / strain
    O.loadTmp("msflow-engine-tests")
    hold_rattlers(box)
    _, u = isotropic_step(box.cell, dict(mode="lumped"))
    assert u / 2000.0 == pytest.approx(1 / (1 + k_skel / EW), rel=0.10)


@pytest.mark.parametrize("law", ["paper", "porosity"])
def test_the_lumped_pressure_follows_its_law_against_the_cells_strain(scene, law):
    # Balls held, the walls compressing the cell: one pressure, du = -M dV/V with M = Ew (paper law) or
    # Ew / n (porosity law, n the cell's porosity), as the spheres' laws (doc/method.md, section 3).
    cell = scene.cell
    hold_balls(scene)
    hold_walls(cell, rate=-0.05)
    fluid = add_engine(mode="lumped", every=1, pressureLaw=law)  # the pressure as of this step
    O.run(1, True)
    v0, u0 = cell.volume(), fluid.meanPressure()
    O.run(199, True)
    v = cell.volume()  # what the next step's update reads: the engine runs before the integrator moves the walls
    O.run(1, True)
    n = 1 - sum(4 / 3 * math.pi * O.bodies[i].shape.radius ** 3 for i in scene.ball_ids) / v
    stiffness = EW if law == "paper" else EW / n
    # log strain, as the core sums it update by update; n changes by 1e-4 of itself over the run
    assert fluid.meanPressure() - u0 == pytest.approx(-stiffness * math.log(v / v0), rel=1e-3)


def test_changing_an_attribute_mid_run_keeps_the_pressures(scene):
    cell = scene.cell
    hold_walls(cell)
    hold_balls(scene)
    fluid = add_engine(mode="coupled", every=1)
    O.run(1, True)
    fluid.setPressures(5000.0)
    fluid.permeability = 2e-3
    O.run(2, True)
    assert fluid.meanPressure() == pytest.approx(5000.0, rel=1e-4)  # lost pressures would read 0
    assert fluid.diagnostics()["networkCorrection"] > 1
    with pytest.raises(ValueError, match="mode"):
        fluid.mode = "fast"


def test_timers_count_the_updates_since_they_were_reset(scene):
    fluid = add_engine(mode="coupled", every=2)
    O.run(10, True)
    fluid.resetTimers()
    assert fluid.timers() == {"gather": 0.0, "core": 0.0, "scatter": 0.0, "updates": 0}
    O.run(10, True)
    t = fluid.timers()
    assert t["updates"] == 5 and fluid.updates == 10 and t["core"] > 0


@pytest.mark.parametrize("every", [1, 5])
def test_skempton_b_of_the_coupled_method_with_the_cell_volume_constraint(box, every):
    O.loadTmp("msflow-engine-tests")
    hold_rattlers(box)
    strain, _ = isotropic_step(box.cell)
    k_skel = 2000.0 / strain
    O.loadTmp("msflow-engine-tests")
    hold_rattlers(box)
    _, u = isotropic_step(box.cell, dict(mode="coupled", every=every))
    assert u / 2000.0 == pytest.approx(1 / (1 + k_skel / EW), rel=0.10)
