"""The candidate lists in an agitated packing (issue 13): a few fast balls each update are searched again
alone instead of rebuilding every list, and the update that follows equals a fresh core's on the same two
configurations (same membership, pressure increments to round-off)."""
import math

import numpy as np

import msflow
from msflow import _core
from msflow.paper import PAPER_FLUID_MODULUS

R = 0.005


def packing(n=3000, seed=4):
    side = (n * 4 / 3 * math.pi * R**3 / 0.58) ** (1 / 3)
    pos, radii, _ = _core.relaxedPacking(n, np.zeros(3), np.full(3, side), R, 0.0, seed, 300)
    lo, hi = np.zeros(3), np.full(3, side)
    points = np.array([lo, hi, lo, hi, lo, hi])
    normals = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    return pos, radii, points, normals


def undrained_core(pos, radii, points, normals):
    # (no cell-volume constraint: a fresh core's first update only records the cell's volume)
    core = msflow.FluidCore(darcy=False, fluidModulus=PAPER_FLUID_MODULUS, cellVolumeConstraint=False)
    core.setBalls(pos, radii)
    core.setWalls(planes=(points, normals))
    return core


def test_fast_balls_are_searched_alone_and_the_next_update_equals_a_fresh_cores():
    pos, radii, points, normals = packing()
    n = len(pos)
    core = undrained_core(pos, radii, points, normals)
    rng = np.random.default_rng(2)
    core.step(pos, 1e-4, points)
    for update in range(20):
        before = np.array(core.pressures())
        new = pos + rng.normal(0, 2e-4 * R, pos.shape)  # the packing creeps ...
        fast = rng.choice(n, n // 50, replace=False)  # ... and 2 % of the balls jump by half a radius
        new[fast] += 0.5 * R * rng.normal(0, 1, (len(fast), 3)) / math.sqrt(3)
        core.step(new, 1e-4, points)
        fresh = undrained_core(pos, radii, points, normals)
        fresh.step(new, 1e-4, points)
        increment = np.array(core.pressures()) - before
        scale = np.abs(increment).max()
        assert np.allclose(increment, fresh.pressures(), rtol=0, atol=1e-9 * scale), update
        assert core.diagnostics()["meanMembers"] == fresh.diagnostics()["meanMembers"]
        pos = new
    d = core.diagnostics()
    assert d["membershipRebuilds"] == 1  # the first update's search only
    assert d["membershipLocalRebuilds"] == 20 and d["refoundBalls"] >= 20 * (n // 50)


def test_a_ball_far_away_costs_the_others_nothing_and_changes_none_of_their_pressures():
    pos, radii, points, normals = packing(2000, 5)
    rng = np.random.default_rng(3)
    new = pos + rng.normal(0, 2e-4 * R, pos.shape)
    plain = undrained_core(pos, radii, points, normals)
    plain.step(new, 1e-4, points)
    far = np.array([[1e3, 1e3, 1e3]])
    stray = undrained_core(np.vstack([pos, far]), np.append(radii, R), points, normals)
    stray.step(np.vstack([new, far + 1.0]), 1e-4, points)  # flying away by a metre an update
    assert np.allclose(np.array(stray.pressures())[:-1], plain.pressures(), rtol=0,
                       atol=1e-9 * np.abs(plain.pressures()).max())
