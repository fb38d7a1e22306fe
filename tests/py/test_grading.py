"""Ball sizes from a grading curve (msflow.grading): the cloud's mass grading is the curve asked for."""
import numpy as np
import pytest

from msflow import grading

PSD = ([0.004, 0.006, 0.012], [0.0, 0.5, 1.0])


def test_sampled_radii_follow_the_mass_grading():
    r = grading.sample_radii(np.random.default_rng(1), 200000, psd=PSD)
    d = 2 * r
    assert d.min() >= 0.004 and d.max() <= 0.012
    mass = d**3
    # Passing fraction at two sieves: the curve's value, linear in between (0.5 at 6 mm, 0.75 at 9 mm).
    # 200,000 balls: the sampling error of a passing fraction is ~0.002; 0.01 is five of it.
    for sieve, passing in ((0.006, 0.5), (0.009, 0.75)):
        assert mass[d <= sieve].sum() / mass.sum() == pytest.approx(passing, abs=0.01)
    assert grading.mean_ball_volume(psd=PSD) == pytest.approx(float(np.mean(np.pi / 6 * mass)), rel=0.01)


def test_uniform_spread_is_makeclouds_rrelfuzz():
    r = grading.sample_radii(np.random.default_rng(2), 100000, r_mean=0.005, spread=0.3)
    assert r.min() >= 0.0035 and r.max() <= 0.0065
    assert grading.mean_ball_volume(0.005, 0.3) == pytest.approx(float(np.mean(4 / 3 * np.pi * r**3)), rel=0.01)
    assert np.all(grading.sample_radii(np.random.default_rng(2), 5, r_mean=0.005) == 0.005)


@pytest.mark.parametrize("text", ["0.01,0.005:0,1", "0.004,0.006:0.2,1", "0.004,0.006:0,0.9", "0.004:1", "a,b:0,1",
                                  "0.004,0.006"])
def test_bad_grading_names_the_option(text):
    with pytest.raises(ValueError, match="--psd"):
        grading.parse_psd(text)
