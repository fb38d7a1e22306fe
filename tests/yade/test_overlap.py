"""The engine's overlap: the core's update runs beside YADE's contact loop and gives the results of the update
run in turn, bit for bit; an engine that moves a wall itself turns it off; a failing update still stops the run.
The scene is the paper's loose specimen in the box cell (185 balls between six walls)."""
import os

import numpy as np
import pytest
from yade import O, Vector3
from yade.wrapper import PyRunner

from engine_scene import add_engine, saved_loose_box

pytestmark = [pytest.mark.filterwarnings("ignore::DeprecationWarning"),
              pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="overlap needs a core that YADE leaves free")]


@pytest.fixture(scope="module")
def box():
    return saved_loose_box("msflow-overlap-tests")


@pytest.fixture
def scene(box):
    O.loadTmp("msflow-overlap-tests")
    return box


def compress(cell, rate=-0.05):
    """All six walls driven by the controller's velocities, so balls, walls and pressures all change."""
    tsc = cell.controller()
    tsc.stressMask = 0
    tsc.goal1 = tsc.goal2 = tsc.goal3 = rate


def launchers():
    return [e for e in O.engines if isinstance(e, PyRunner) and "_launch(" in e.command]


def run_and_record(scene, steps, **kw):
    compress(scene.cell)
    fluid = add_engine(mode="coupled", **kw)
    O.run(steps, True)
    return fluid, fluid.pressures()[scene.ball_ids], fluid._ballForces.copy(), fluid._wallForces.copy()


@pytest.mark.parametrize("every", [1, 3])
def test_overlapped_updates_give_the_same_pressures_and_forces_bit_for_bit(scene, every):
    _, p0, b0, w0 = run_and_record(scene, 150, every=every, overlap=False)
    assert not launchers()
    O.loadTmp("msflow-overlap-tests")
    fluid, p1, b1, w1 = run_and_record(scene, 150, every=every)
    assert len(launchers()) == 1
    # the first update scans the scene and puts the launcher in place; every later one overlaps
    assert fluid.diagnostics()["overlappedUpdates"] == fluid.updates - 1 == 150 // every - 1 + (150 % every > 0)
    assert np.abs(p0).max() > 100.0  # the walls compressed the fluid: the comparison compares something
    assert np.array_equal(p0, p1) and np.array_equal(b0, b1) and np.array_equal(w0, w1)


@pytest.mark.parametrize("first", ["run(1)", "step()"])
def test_a_change_to_o_engines_after_the_first_update_is_kept(scene, first):
    # YADE installs a change of O.engines made inside a step at the start of the next one, over any change
    # made at the prompt in between: the launcher must go in only in a step the loop follows with another
    compress(scene.cell)
    fluid = add_engine(mode="coupled", every=1)
    O.run(1, True) if first == "run(1)" else O.step()
    O.engines = O.engines + [PyRunner(command="pass", iterPeriod=1, label="mine")]
    O.run(10, True)
    assert "mine" in [e.label for e in O.engines]
    assert len(launchers()) == 1 and fluid.diagnostics()["overlappedUpdates"] > 0


def test_a_query_between_the_start_of_the_step_and_the_engine_completes_the_update_once(scene):
    fluid, _, _, _ = run_and_record(scene, 20, every=1)
    seen = []
    __import__("__main__").__dict__.update(seen=seen, fluid=fluid)  # where PyRunner commands run
    engines = list(O.engines)
    engines.insert(1, PyRunner(command="seen.append(fluid.meanPressure())", iterPeriod=1))  # right after the launcher
    O.engines = engines
    updates = fluid.updates
    O.run(10, True)
    assert fluid.updates == updates + 10  # one update a step, not two
    assert len(seen) == 10 and seen[-1] == fluid.meanPressure()


def test_an_engine_that_moves_a_wall_itself_turns_overlap_off(scene, capfd):
    fluid, _, _, _ = run_and_record(scene, 5, every=1)
    wall = scene.cell.wall_ids[2]
    engines = list(O.engines)
    engines.insert(1, PyRunner(command=f"O.bodies[{wall}].state.pos += Vector3(0, 1e-7, 0)", iterPeriod=1))
    O.engines = engines
    __import__("__main__").__dict__["Vector3"] = Vector3
    overlapped = fluid.diagnostics()["overlappedUpdates"]
    O.run(10, True)
    assert "moved between the start of the step and this engine" in capfd.readouterr().out
    assert fluid.diagnostics()["overlappedUpdates"] == overlapped + 1  # the one that found it, then none
    assert fluid.updates == 15 and np.all(np.isfinite(fluid.pressures()[scene.ball_ids]))


def test_a_failing_background_update_stops_the_run_with_its_error(scene):
    # Without sub-stepping a permeability 10^5 times the paper's makes the explicit Darcy step diverge (by
    # about 10^4 a step); the balls are held, or the pressures would blow the specimen apart first.
    for i in scene.ball_ids:
        O.bodies[i].state.blockedDOFs = "xyzXYZ"
        O.bodies[i].state.vel = (0, 0, 0)
    # two steps: the launcher goes in during the first (engine_list), so the failing updates are background ones
    fluid, _, _, _ = run_and_record(scene, 2, every=1, permeability=100.0, substepping=False)
    with pytest.raises(RuntimeError):
        O.run(200, True)
    assert isinstance(fluid.lastError, FloatingPointError)
    assert "Darcy step" in str(fluid.lastError)
    assert fluid.diagnostics()["overlappedUpdates"] > 0
