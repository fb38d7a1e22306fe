"""The divergence guard's bound and its list of likely causes (msflow.divergence), as pure functions."""
import pytest

from msflow import divergence


def test_the_bound_is_factor_times_the_largest_held_stress_and_the_mean_is_capped():
    # walls at 20 and 5 kPa (the first update's 37 kPa is passed in as one more stress by the engine)
    assert divergence.bound([20e3, 5e3, 37e3], 0.0, 6.3e6, 1e3) == pytest.approx(10 * 37e3)
    # a mean beyond every wall stress counts, up to 0.1 M
    assert divergence.bound([20e3], 0.0, 6.3e6, 5e5) == pytest.approx(10 * 5e5)
    assert divergence.bound([20e3], 0.0, 6.3e6, 1e9) == pytest.approx(10 * 6.3e5)
    # nothing loaded: the fluid modulus itself
    assert divergence.bound([], 0.0, 6.3e6) == pytest.approx(10 * 6.3e6)


def test_a_box_without_a_skeleton_is_named_first_and_a_sound_scene_gets_the_dem_sentence():
    found = divergence.causes(1, 4, 0.0, 1.0, 1e-6, 2e-6, None, 0.5, damping=0.7, contactsPerBall=0.38)
    assert "not a packing" in found[0] and "0.38 contacts" in found[0]
    sound = divergence.causes(1, 4, 0.0, 1.0, 1e-6, 2e-6, None, 0.5, damping=0.7, contactsPerBall=5.2)
    assert len(sound) == 1 and "check the DEM itself" in sound[0]
    # a DEM step twice the critical one outranks a packing at 1.5 contacts per ball (ratio 2 against 1.33)
    both = divergence.causes(1, 4, 0.0, 1.0, 4e-6, 2e-6, None, 0.5, damping=0.7, contactsPerBall=1.5)
    assert "O.dt" in both[0] and "not a packing" in both[1]
