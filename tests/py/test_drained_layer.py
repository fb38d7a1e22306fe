"""The layer of balls at a drained wall (doc/method.md section 10, 8.): with drainedGap, a member's image across
a drained wall stays out of its sphere's strain, so the approach of a ball to the drain compresses nothing the
drain does not take, while an affine motion is still read exactly."""
import math

import numpy as np
import pytest

from conftest import box_planes
from msflow import FluidCore, _core

R = 0.005


def packed_core(drained, gap=True, n=400, seed=5):
    """A core on a relaxed packing in its box with wall images, its -x wall drained if *drained* (drainedGap =
    *gap*), stepped at rest (no Darcy: the undrained spring alone); returns (core, positions, box side)."""
    side = (n * 4 / 3 * math.pi * R**3 / 0.55) ** (1 / 3)
    pos, radii, _ = _core.relaxedPacking(n, np.zeros(3), np.full(3, side), R, 0.0, seed, 300)
    core = FluidCore(fluidModulus=1e8, permeability=0.0, darcy=False, pressureLaw="porosity", wallImages=True,
                     drainedGap=gap)
    core.setBalls(pos, radii)
    core.setWalls(planes=box_planes(np.zeros(3), np.full(3, side)), drained=[drained] + [False] * 5)
    core.step(pos, 0.0)
    return core, np.asarray(pos), side


def own_stiffness(core, pos):
    """For each ball whose sphere cuts the -x wall: K_f's diagonal entry along its motion towards the wall alone
    (positive: the fluid's force on it opposes the move)."""
    own = []
    for i in np.flatnonzero(pos[:, 0] < 2 * R):
        v = np.zeros(pos.shape)
        v[i, 0] = -1.0
        own.append(-np.asarray(core.fluidStiffnessProduct(v)).reshape(pos.shape)[i, 0])
    return np.array(own)


@pytest.mark.parametrize("drained", [False, True])
def test_with_a_drained_gap_a_ball_of_the_wall_layer_moving_to_the_wall_is_pushed_back(drained):
    core, pos, _ = packed_core(drained)
    own = own_stiffness(core, pos)
    assert len(own) > 20 and own.min() > 0


def test_without_it_the_drained_layer_has_balls_that_the_fluid_pushes_on():
    # The images in the strain: a ball at a drained wall compresses its sphere by nearing its own image, and
    # the seepage force towards the drain pushes it on (17 of the 46 on this packing); at a closed wall the
    # even image leaves no gradient towards the wall, and every entry is positive.
    drained = own_stiffness(*packed_core(True, gap=False)[:2])
    closed = own_stiffness(*packed_core(False, gap=False)[:2])
    assert (drained < 0).mean() > 0.2 and closed.min() > 0


def test_an_affine_compression_towards_a_drained_wall_is_read_exactly():
    # The spheres at the drained wall fit their real members alone, which an affine motion moves affinely.
    core, pos, side = packed_core(True)
    strain = -1e-4
    moved = pos.copy()
    moved[:, 0] *= 1 + strain  # towards the drained wall at x = 0, which stays
    walls = box_planes(np.zeros(3), np.array([side * (1 + strain), side, side]))[0]
    core.step(moved, 0.0, walls)
    assert np.allclose(core.volumetricIncrements(), math.log1p(strain), rtol=1e-6, atol=0)
