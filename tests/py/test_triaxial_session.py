"""The 3D view's pore-pressure colours (msflow.triaxial_session.pressure_colour)."""
import math

import pytest

from msflow.triaxial_session import pressure_colour

SCALE = 20e3


def test_zero_is_white_and_plus_and_minus_the_scale_are_full_red_and_full_blue():
    assert pressure_colour(0.0, SCALE) == (1.0, 1.0, 1.0)
    assert pressure_colour(SCALE, SCALE) == (1.0, 0.0, 0.0)
    assert pressure_colour(-SCALE, SCALE) == (0.0, 0.0, 1.0)
    assert pressure_colour(0.5 * SCALE, SCALE) == pytest.approx((1.0, 0.5, 0.5))


def test_beyond_the_scale_the_colour_saturates_and_stays_in_range():
    assert pressure_colour(1e3 * SCALE, SCALE) == (1.0, 0.0, 0.0)
    assert pressure_colour(-1e3 * SCALE, SCALE) == (0.0, 0.0, 1.0)
    for u in (-3 * SCALE, -0.3 * SCALE, 0.7 * SCALE, 5 * SCALE):
        assert all(0.0 <= c <= 1.0 for c in pressure_colour(u, SCALE))


def test_the_red_share_grows_with_the_pressure():
    whiteness = [sum(pressure_colour(u, SCALE)[1:]) for u in (0.0, 0.25 * SCALE, 0.5 * SCALE, SCALE)]
    assert whiteness == sorted(whiteness, reverse=True) and len(set(whiteness)) == 4


@pytest.mark.parametrize("u, scale", [(math.nan, SCALE), (math.inf, SCALE), (1.0, 0.0), (1.0, -SCALE)])
def test_no_pressure_to_show_is_grey(u, scale):
    assert pressure_colour(u, scale) == (0.5, 0.5, 0.5)
