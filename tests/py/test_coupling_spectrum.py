"""The coupled system's stability criterion (msflow.coupling_spectrum) against direct integration: leapfrog with
YADE's local damping, as NewtonIntegrator integrates the balls."""
import math

import numpy as np
import pytest

from msflow import coupling_spectrum as cs


def growth_rate(K, damping, dt=0.01, steps=20000):
    """The amplitude's growth rate [1/s] of m x'' = -K x (m = 1) under YADE's local damping (each force
    component scaled by 1 - d sign(f v)), from x = (1, 1, ...) at rest, fitted over the run's periods."""
    x, v, amplitude = np.ones(len(K)), np.zeros(len(K)), []
    for _ in range(steps):
        f = -K @ x
        f *= 1 - damping * np.sign(f * v)
        v += f * dt
        x += v * dt
        amplitude.append(np.abs(x).max())
    window = 700  # about one period at omega 1
    top = [max(amplitude[i:i + window]) for i in range(0, steps - window, window)]
    return float(np.polyfit(np.arange(len(top)) * window * dt, np.log(top), 1)[0])


def test_a_flutter_mode_grows_below_the_damping_it_needs_and_decays_above():
    # A non-symmetric stiffness, [[1, b], [-b, 1]]: eigenvalues 1 +- i b, a mode that grows at g = Im sqrt.
    K = np.array([[1.0, 0.2], [-0.2, 1.0]])
    lam = np.linalg.eigvals(K)
    need = float(cs.dampingNeeded(lam).max())
    g = float(np.abs(np.sqrt(lam.astype(complex)).imag).max())
    assert growth_rate(K, 0.0) == pytest.approx(g, rel=0.05)
    assert growth_rate(K, 0.8 * need) > 0 > growth_rate(K, 1.25 * need)
    assert cs.negativeModes(lam) == 0
    assert cs.dampingNeeded(np.linalg.eigvals(np.diag([1.0, 2.0]))).max() == 0  # symmetric: nothing to hold


def test_a_negative_mode_is_counted_and_no_damping_holds_it():
    K = np.array([[1.0, 0.0], [0.0, -0.1]])
    lam = np.linalg.eigvals(K)
    assert cs.negativeModes(lam) == 1
    assert np.isinf(cs.dampingNeeded(lam)).sum() == 1
    assert growth_rate(K, 0.9) > 0


def test_the_modes_damping_does_not_hold_are_located_on_the_balls_they_move():
    # Three balls: the second pushed off by a negative spring stronger than its contacts' and coupled to the
    # others only weakly (three negative modes, nearly all on it); the first and third joined by a circulatory
    # pair of strength b in x and y (flutter, need pi g / omega with s^2 = 1 +- i b).
    n, masses = 3, np.array([1.0, 2.0, 1.0])
    K = np.eye(3 * n) * 1.0
    K[3:6, 3:6] = -4.0 * np.eye(3)
    K[0, 3] = K[3, 0] = K[6, 3] = K[3, 6] = 0.05
    b = 0.8
    K[0, 6], K[6, 0] = b, -b
    K[1, 7], K[7, 1] = b, -b
    lam = cs.eigenvalues(K, masses)
    found = cs.unheldModes(K, masses, {"second": [1], "ends": [0, 2]}, damping=0.7)
    negative = [m for m in found if math.isinf(m["need"])]
    assert len(negative) == 3 == cs.negativeModes(lam)
    assert negative[0]["lam"].real == pytest.approx(-2.0, rel=1e-2)  # -4 / m over the ball's mass 2
    assert all(m["shares"]["second"] > 0.99 for m in negative)
    flutter = [m for m in found if not math.isinf(m["need"])]
    s = np.sqrt(complex(1, b))
    assert len(flutter) == 2  # one of each conjugate pair, the x and the y one
    assert all(m["need"] == pytest.approx(math.pi * abs(s.imag) / abs(s.real), rel=1e-2) for m in flutter)
    assert all(m["shares"]["ends"] > 0.99 for m in flutter)
    above = cs.unheldModes(K, masses, {}, damping=2.0)  # above every flutter's need, only the negative ones remain
    assert [m["lam"] for m in above] == [m["lam"] for m in negative]


def test_the_contact_matrix_of_a_chain_has_its_known_top_and_critical_step():
    # n balls in a line along x, neighbours joined by kn, the two ends held by walls: the fixed-fixed chain,
    # omega_max^2 = 2 kn / m (1 + cos(pi / (n + 1))).
    n, kn, m = 12, 4.0, 1.0
    pairs = [(-1, 0)] + [(i, i + 1) for i in range(n - 1)] + [(n - 1, -1)]
    K = cs.contactMatrix(n, pairs, [(1.0, 0.0, 0.0)] * len(pairs), [kn] * len(pairs), [0.0] * len(pairs))
    lam = cs.eigenvalues(K, np.full(n, m))
    top = 2 * kn / m * (1 + math.cos(math.pi / (n + 1)))
    assert float(np.abs(lam).max()) == pytest.approx(top)
    assert cs.criticalStep(lam) == pytest.approx(2 / math.sqrt(top))
