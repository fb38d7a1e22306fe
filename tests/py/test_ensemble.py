"""msflow.ensemble: the replica statistics of the shear ensembles, on ensembles drawn from known distributions."""
import math

import numpy as np
import pytest

from msflow import ensemble


def draws(n, offset=0.0, sigma=1.0, columns=50, seed=0):
    """*n* replicas of *columns* independent normal entries of mean *offset* and standard deviation *sigma*."""
    return np.random.default_rng(seed).normal(offset, sigma, (n, columns))


def test_on_grid_interpolates_and_stops_at_the_shortest_curve():
    grid, m = ensemble.on_grid([([0, 0.1], [0, 1]), ([0.05, 0, 0.08], [0.5, 0, 0.8])], points=5)
    assert grid[-1] == pytest.approx(0.08)
    np.testing.assert_allclose(m, [10 * grid, 10 * grid], atol=1e-12)  # both are v = 10 e, one given unsorted


def test_on_grid_refuses_curves_without_a_shared_range():
    with pytest.raises(ValueError):
        ensemble.on_grid([([0, 0], [1, 2])])
    with pytest.raises(ValueError):
        ensemble.on_grid([])


def test_pooled_std_weights_each_ensemble_by_its_degrees_of_freedom():
    a = np.array([[0.0], [2.0]])                 # variance 2, 1 degree of freedom
    b = np.array([[0.0], [3.0], [6.0], [9.0]])   # variance 15, 3 degrees of freedom
    assert ensemble.pooled_std(a, b)[0] == pytest.approx(math.sqrt((2 + 3 * 15) / 4))
    with pytest.raises(ValueError):
        ensemble.pooled_std(a[:1], b)


def test_one_distribution_gives_the_chance_separation():
    # two ensembles of 8 from one distribution: z = sqrt(1/8 + 1/8) = 0.5 on average (over 400 columns the
    # estimate's own scatter is a few percent)
    s = ensemble.separation(draws(8, columns=400, seed=1), draws(8, columns=400, seed=2))
    assert s["chance_z"] == pytest.approx(0.5)
    assert s["z"] == pytest.approx(0.5, rel=0.15)
    assert ensemble.verdict(s["z"], s["chance_z"]) == "indistinguishable"


def test_an_offset_of_three_spreads_is_distinguishable():
    a, b = draws(8, 0.0, 2.0, 400, seed=3), draws(8, 6.0, 2.0, 400, seed=4)
    s = ensemble.separation(a, b)
    assert s["spread"] == pytest.approx(2.0, rel=0.05)
    assert s["d"] == pytest.approx(math.sqrt(36 + 4 * 0.25), rel=0.05)  # the offset, plus the means' scatter
    assert s["z"] == pytest.approx(math.sqrt(9 + 0.25), rel=0.05)
    assert ensemble.verdict(s["z"], s["chance_z"]) == "distinguishable"


def test_a_small_offset_shows_in_the_means_before_the_replicas():
    s = ensemble.separation(draws(8, 0.0, 1.0, 400, seed=5), draws(8, 1.2, 1.0, 400, seed=6))
    assert 1.0 < s["z"] < 2.0
    assert ensemble.verdict(s["z"], s["chance_z"]) == "means differ"


def test_replica_vectors_stack_u_and_p_over_the_confining_stress():
    runs = [[(0.0, 0.0, 20e3, 0), (0.1, 10e3, 10e3, 0)], [(0.0, 0.0, 20e3, 0), (0.05, 4e3, 14e3, 0)]]
    grid, x = ensemble.replica_vectors(runs, 20e3, points=3)
    assert grid[-1] == pytest.approx(0.05)
    np.testing.assert_allclose(x[0], [0, 0.125, 0.25, 1.0, 0.875, 0.75])
    np.testing.assert_allclose(x[1], [0, 0.1, 0.2, 1.0, 0.85, 0.7])
