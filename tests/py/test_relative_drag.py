"""Darcy's drag on a ball's motion relative to its neighbours (msflow.relative_drag): the coefficient is Darcy's,
and the force held over each interval makes the relative velocity decay exactly as the drag alone would,
exp(-beta t / m), where beta T / m is below its bound, and by at most 1 / reach per interval above it (sealed pores
included), the bound that keeps neighbours moving against each other from overshooting."""
import math

import numpy as np
import pytest

from msflow import relative_drag


def test_the_coefficient_is_darcys_share_of_one_ball():
    # r = 2.5 mm, phi = 0.6, k = 1e-3 m/s: n^2 gamma_w V / (k phi) = 0.16 * 9810 * 6.545e-8 / 6e-4
    beta = relative_drag.coefficient([0.0025], [0.6], 1e-3)
    assert beta[0] == pytest.approx(0.16 * 1000 * 9.81 * 4 / 3 * math.pi * 0.0025 ** 3 / (1e-3 * 0.6), rel=1e-12)
    # a looser sphere drags more (n^2 / phi grows as phi falls)
    assert relative_drag.coefficient([0.0025], [0.5], 1e-3)[0] > beta[0]
    with pytest.raises(ValueError, match="conductivity"):
        relative_drag.coefficient([0.0025], [0.6], 0.0)


@pytest.mark.parametrize("ratio", [0.01, 0.5, 3.0, None])
def test_the_held_force_makes_the_relative_velocity_decay_as_darcys_drag_alone_within_its_bound(ratio):
    # One ball moving at v through neighbours at rest (reach 2), the force of each interval T held over the next:
    # v_n is v0 exp(-beta n T / m) exactly while 1 - exp(-beta T / m) <= 1 / 2 (ratio 0.01, 0.5), and v0 / 2^n
    # above (ratio 3, and None: sealed pores).
    m, T, v0 = 2.0e-4, 1e-5, np.array([1e-3, -2e-3, 5e-4])
    beta = None if ratio is None else np.array([ratio * m / T])
    v = v0.copy()
    for n in range(1, 21):
        f = relative_drag.forces([v * T], [2.0], T, T, [m], beta)[0]
        v = v + f * T / m
        kept = 0.5 if ratio is None or ratio > math.log(2) else math.exp(-ratio)
        assert np.abs(v - v0 * kept ** n).max() <= 1e-12 * np.abs(v0).max()


def test_neighbours_moving_against_each_other_do_not_overshoot_in_the_sealed_limit():
    # Two balls moving apart, each the other's only member: each one's relative motion is twice its own, and its
    # reach is 2. The drag takes out half the relative motion per interval: both stop in one, with no reversal,
    # where g = 1 (no bound) would reverse them (v -> -v: marginal, and beyond it with a larger reach).
    m, T = 2.0e-4, 1e-5
    v = np.array([[1e-3, 0.0, 0.0], [-1e-3, 0.0, 0.0]])
    relative = np.array([v[0] - v[1], v[1] - v[0]]) * T
    f = relative_drag.forces(relative, [2.0, 2.0], T, T, [m, m], None)
    assert np.abs(v + f * T / m).max() <= 1e-15


def test_a_small_drag_is_beta_times_the_relative_velocity_and_none_without_an_interval():
    m, T = 2.0e-4, 1e-5
    beta = np.array([1e-4 * m / T])
    d = np.array([[1e-9, 0.0, -2e-9]])
    f = relative_drag.forces(d, [2.0], T, T, [m], beta)
    assert f == pytest.approx(-beta[0] * d / T, rel=1e-4)  # (1 - exp(-x)) / x = 1 - x / 2: 5e-5 off
    assert not relative_drag.forces(d, [2.0], 0.0, T, [m], beta).any()
    # w is measured over the last interval, the force is held over the next
    assert relative_drag.forces(d, [2.0], 2 * T, T, [m], None) == pytest.approx(-m * d / (2 * 2 * T * T))


def test_the_core_gives_each_balls_motion_relative_to_its_members_and_its_reach(lattice_box):
    import msflow
    pos, radii, lo, hi = lattice_box
    core = msflow.FluidCore(darcy=False)
    core.setBalls(pos, radii)
    with pytest.raises(RuntimeError, match="relativeMotion"):
        core.relativeMotion()
    core.step(pos, 0.0)
    # the whole lattice sheared and shifted, one ball moved on top of that: only that ball moves relative to
    # its members (its neighbours' references lean on it, so they move a little against it too)
    g = np.array([[0, 3e-4, 0], [0, 0, 0], [-2e-4, 0, 1e-4]])
    moved = pos + (pos - pos.mean(axis=0)) @ g.T + [1e-6, 0, 0]
    ball = int(np.argmin(np.linalg.norm(pos - pos.mean(axis=0), axis=1)))  # the most central ball
    d = np.array([2e-6, -1e-6, 5e-7])
    moved[ball] += d
    core.step(moved, 1e-5)
    rel, reach = core.relativeMotion()
    assert rel.shape == (len(pos), 3) and reach.shape == (len(pos),)
    assert np.abs(rel[ball] - d).max() <= 1e-9 * np.abs(d).max()  # (its members' fit leaves it out)
    untouched = np.linalg.norm(pos - pos[ball], axis=1) > 0.035  # (beyond every sphere that holds it)
    assert untouched.sum() > 50 and np.abs(rel[untouched]).max() <= 1e-9 * 1e-5
    assert (reach >= 2.0 - 1e-12).all()
