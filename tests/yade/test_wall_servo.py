"""The servo's speed caps (msflow.wall_servo.cappedSpeeds): walls coupled by a closed cell's fluid are solved
again when one reaches its cap, so the cap changes their shape, not the fluid's volume; uncoupled walls and
walls within their caps move exactly as the law's displacements say."""
import numpy as np
from yade import O  # noqa: F401  (msflow.wall_servo reads O; YADE's process provides it)

from msflow import wall_servo
from msflow.fluid_stiffness import cellCoupling

WATER = 2.2e9
# The medium cylinder's walls: the ring (lateral area) and the top platen (cross-section), its volume.
AREAS = np.array([0.0157, 0.00196])
VOLUME = 1.96e-4
SPAN, GAIN = 4 * 2e-7, 1.0
CAPS = np.array([0.05, 0.1])


def pressure_change(v, modulus=WATER):
    """The closed cell's pressure change [Pa] from the walls' outward speeds over one period."""
    return -cellCoupling(modulus, VOLUME) * float(np.sum(AREAS * v)) * SPAN


def test_a_liquefied_cells_walls_change_its_shape_at_the_cap_and_hold_its_pressure():
    # No contacts left (a liquefied specimen): the ring wants sigma3 and the platen sigma3 + q, which one fluid
    # cannot give both. The law's answer is a change of shape, far beyond the caps.
    errors = np.array([-50.0, -50.0 - 400.0])  # Pa: both walls' stress below their goals, the platen's by q more
    k = np.array([1.0, 1.0])  # N/m: a contact's is ~1e5
    d = wall_servo.displacements(errors, AREAS, k, WATER, VOLUME)
    assert np.all(np.abs(GAIN * d / SPAN) > CAPS)
    v = wall_servo.cappedSpeeds(errors, AREAS, k, WATER, VOLUME, SPAN, GAIN, CAPS)
    assert np.all(np.abs(v) <= CAPS * (1 + 1e-12))
    # The platen (the larger speed over its cap) moves at the cap; the ring makes up its volume, so the pressure
    # rises by the ring's error and no more: the ring's law, (k / A) d + (M / V) sum A d = e, with k ~ 0. To
    # the closed form's round-off, 2.2e-16 x M A^2 / (V k) = 6e-7 of the ring's displacement, times 35 here (the
    # net volume change is 1/35 of the platen's): 2e-5.
    assert abs(v[1]) == CAPS[1]
    assert abs(pressure_change(v) - (-errors[0])) < 1e-4 * abs(errors[0])
    # Each wall clipped alone would have moved the fluid's volume by both caps: a pressure change of
    # M / V x (A_ring cap_ring - A_platen cap_platen) x period, 5.3 kPa (a quarter of sigma3 = 20 kPa, a hundred
    # times the ring's error) in one servo period, and as much in the next.
    alone = np.clip(GAIN * d / SPAN, -CAPS, CAPS)
    assert abs(pressure_change(alone)) > 100 * abs(errors[0])


def test_walls_within_their_caps_and_walls_without_a_fluid_move_as_the_law_says_to_the_bit():
    rng = np.random.default_rng(7)
    errors, k = rng.normal(0, 300, 2), rng.uniform(1e5, 1e6, 2)
    d = wall_servo.displacements(errors, AREAS, k, WATER, VOLUME, 1e-9)
    wide = np.abs(GAIN * d / SPAN) * 2
    assert np.array_equal(wall_servo.cappedSpeeds(errors, AREAS, k, WATER, VOLUME, SPAN, GAIN, wide, 1e-9),
                          GAIN * d / SPAN)
    # No fluid: each wall is solved alone, so the caps clip each alone.
    errors = np.array([-5e3, 2e4])
    k = np.array([1.0, 1e6])
    dry = wall_servo.displacements(errors, AREAS, k, 0.0, VOLUME)
    v = wall_servo.cappedSpeeds(errors, AREAS, k, 0.0, VOLUME, SPAN, GAIN, CAPS)
    assert np.array_equal(v, np.clip(GAIN * dry / SPAN, -CAPS, CAPS))
    assert abs(v[0]) == CAPS[0]


def test_with_the_measured_spring_the_capped_wall_pushes_the_others_through_it():
    # The matrix path (the engine's measured wall springs): the free wall solves its row with the capped wall's
    # displacement known, the same answer as the closed form when the matrix is the cell's spring.
    errors, k = np.array([-50.0, -450.0]), np.array([1.0, 1.0])
    cell = WATER * np.outer(AREAS, AREAS) / VOLUME
    closed = wall_servo.cappedSpeeds(errors, AREAS, k, WATER, VOLUME, SPAN, GAIN, CAPS)
    matrix = wall_servo.cappedSpeeds(errors, AREAS, k, WATER, VOLUME, SPAN, GAIN, CAPS, spring=cell)
    np.testing.assert_allclose(matrix, closed, rtol=1e-5)  # the closed form's round-off, 6e-7 (above)
    assert abs(matrix[1]) == CAPS[1]
