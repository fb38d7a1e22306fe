"""The walls' fluid springs as the engine measures them (MeasurementSphereFlowEngine.wallSpring) and the servo's
solve with them (msflow.wall_servo): the cell's spring is a special case of the matrix path, groups sum their
walls, a drained wall is no spring, and the lumped mode leaves the servo on the cell's spring."""
import numpy as np
import pytest
from yade import O

from engine_scene import add_engine, loose_box_fixtures
from msflow import wall_servo

TMP = "wall-spring"


box, scene = loose_box_fixtures(TMP)


def test_the_cells_spring_as_a_matrix_gives_the_closed_form_displacements():
    # (diag(k) + K) d = A e with K = M A_w A_j / V is the closed form of wall_servo's docstring: two derivations.
    rng = np.random.default_rng(3)
    areas, k, errors = rng.uniform(1e-3, 4e-3, 4), rng.uniform(1e5, 1e7, 4), rng.normal(0, 500, 4)
    modulus, volume = 2.2e9, 1.3e-4
    cell = modulus * np.outer(areas, areas) / volume
    closed = wall_servo.displacements(errors, areas, k, modulus, volume)
    solved = wall_servo.displacements(errors, areas, k, modulus, volume, spring=cell)
    np.testing.assert_allclose(solved, closed, rtol=1e-10)
    # and with the spring left out, each wall against its contacts alone
    np.testing.assert_allclose(wall_servo.displacements(errors, areas, k, modulus, volume, spring=np.zeros((4, 4))),
                               areas * errors / k, rtol=1e-12)


def test_groups_sum_their_walls_and_a_drained_wall_is_no_spring(scene):
    walls = scene.cell.wall_ids
    fluid = add_engine(mode="coupled", every=1, drainedWalls=[walls[3]])
    assert fluid.wallSpring([[w] for w in walls]) is None  # before the first update
    O.run(3, True)
    single = fluid.wallSpring([[w] for w in walls])
    assert single.shape == (6, 6)
    assert np.all(single[3] == 0.0)  # the drained top holds its pressure
    closed = [i for i in range(6) if i != 3]
    assert np.all(np.diag(single)[closed] > 0)
    pair = fluid.wallSpring([[walls[0], walls[1]], [walls[4]]])
    np.testing.assert_allclose(pair[0, 0], single[np.ix_([0, 1], [0, 1])].sum(), rtol=1e-12)
    np.testing.assert_allclose(pair[0, 1], single[0, 4] + single[1, 4], rtol=1e-12)
    with pytest.raises(ValueError):
        fluid.wallSpring([[scene.ball_ids[0]]])


def test_the_lumped_mode_leaves_the_servo_on_the_cells_spring(scene):
    fluid = add_engine(mode="lumped")
    O.run(3, True)
    assert fluid.wallSpring([[w] for w in scene.cell.wall_ids]) is None
