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


def test_sealed_spheres_may_hold_a_quarter_of_the_fluid_stiffness():
    # a void closing in a sealed sphere: 14 % of local strain at M = 3.16 MPa is 440 kPa, beyond 10 x 43 kPa
    assert divergence.bound([43e3], 0.0, 3.16e6) == pytest.approx(4.3e5)
    assert divergence.bound([43e3], 0.0, 3.16e6, sealed=True) == pytest.approx(0.25 * 3.16e6)
    assert divergence.bound([43e3], 0.0, 3.16e6, fluidStiffness=6e6, sealed=True) == pytest.approx(0.25 * 6e6)
    # where the walls carry more, they decide as before
    assert divergence.bound([2e5], 0.0, 3.16e6, sealed=True) == pytest.approx(10 * 2e5)


def test_a_box_without_a_skeleton_is_named_first_and_a_sound_scene_gets_the_dem_sentence():
    found = divergence.causes(1, 4, 0.0, 1.0, 1e-6, 2e-6, None, 0.5, damping=0.7, contactsPerBall=0.38)
    assert "not a packing" in found[0] and "0.38 contacts" in found[0]
    sound = divergence.causes(1, 4, 0.0, 1.0, 1e-6, 2e-6, None, 0.5, damping=0.7, contactsPerBall=5.2)
    assert len(sound) == 1 and "check the DEM itself" in sound[0]
    # a DEM step twice the critical one outranks a packing at 1.5 contacts per ball (ratio 2 against 1.33)
    both = divergence.causes(1, 4, 0.0, 1.0, 4e-6, 2e-6, None, 0.5, damping=0.7, contactsPerBall=1.5)
    assert "O.dt" in both[0] and "not a packing" in both[1]


def test_a_sphere_at_a_drained_wall_names_the_drained_layer_below_the_damping_that_held_it():
    at = divergence.causes(1, 4, 0.0, 1.0, 1e-6, 2e-6, None, 0.5, damping=0.2, contactsPerBall=5.2, wallImages=True,
                           drainedLayerBall=189)
    assert len(at) == 1 and "ball 189 cuts a drained wall" in at[0] and "set drainedGap=True" in at[0]
    # with the gap drained there is no such mode to name
    gap = divergence.causes(1, 4, 0.0, 1.0, 1e-6, 2e-6, None, 0.5, damping=0.2, contactsPerBall=5.2, wallImages=True,
                            drainedLayerBall=189, drainedGap=True)
    assert len(gap) == 1 and "check the DEM itself" in gap[0]
    # held by the damping that held the Mandel column, or not a sphere of the layer: the DEM sentence
    for damping, ball in ((0.7, 189), (0.2, None)):
        found = divergence.causes(1, 4, 0.0, 1.0, 1e-6, 2e-6, None, 0.5, damping=damping, contactsPerBall=5.2,
                                  wallImages=True, drainedLayerBall=ball)
        assert len(found) == 1 and "check the DEM itself" in found[0]
    # a DEM step four times the critical one outranks the layer at damping 0.2 (4 against 3.5)
    both = divergence.causes(1, 4, 0.0, 1.0, 8e-6, 2e-6, None, 0.5, damping=0.2, contactsPerBall=5.2,
                             wallImages=True, drainedLayerBall=189)
    assert "O.dt" in both[0] and "drained wall" in both[1]
