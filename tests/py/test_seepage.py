"""msflow.seepage: the exact mean pressure of seepage under a uniform compression, against a finite-difference
solution of the same equation (an independent method), and its error measures."""
import numpy as np

from msflow import seepage


def finite_difference_mean(times, cells=100):
    """Mean of w / (1/3) for dw/dT = w'' + 1 on [0, 1], w(0) = 0 (drained), w'(1) = 0 (closed), w = 0 at T = 0:
    explicit scheme, the steady mean of w being 1/3."""
    dz = 1.0 / cells
    dT = 0.25 * dz * dz
    w = np.zeros(cells + 1)  # nodes at z = 0 .. 1
    out, T = [], 0.0
    for target in times:
        while T < target - 1e-12:
            lap = np.empty_like(w)
            lap[1:-1] = w[2:] - 2 * w[1:-1] + w[:-2]
            lap[-1] = 2 * (w[-2] - w[-1])  # mirror node: no flux at the closed face
            w[1:] += dT / (dz * dz) * lap[1:] + dT
            T += dT
        out.append(3 * np.trapz(w, dx=dz))
    return np.array(out)


def test_the_series_matches_a_finite_difference_solution():
    times = [0.05, 0.2, 0.5, 1.0, 2.0]
    exact = np.array([seepage.meanRatio(t) for t in times])
    assert np.max(np.abs(exact - finite_difference_mean(times))) < 2e-3  # the scheme's error at 100 cells


def test_the_series_starts_at_zero_and_ends_steady():
    assert abs(seepage.meanRatio(0.0)) < 1e-6
    assert abs(seepage.meanRatio(5.0) - 1) < 1e-5


def test_steady_mean_is_a_third_of_the_parabola_peak():
    # u(z) = r rho g / k (H z - z^2 / 2): its peak, at the closed face, is r rho g H^2 / (2 k)
    rate, k, h = 1e-3, 1e-4, 0.3
    peak = rate * seepage.RHO_W * seepage.G * h * h / (2 * k)
    assert abs(seepage.steadyMean(rate, k, h) - peak * 2 / 3) < 1e-9 * peak


def test_errors_of_an_exact_record_and_of_a_shifted_one():
    T = np.linspace(0.05, 2.0, 80)
    exact = [(t, seepage.meanRatio(t)) for t in T]
    e = seepage.errors(exact)
    assert e["transient"] < 1e-12 and abs(e["steady"]) < 1e-12
    e = seepage.errors([(t, 1.03 * r) for t, r in exact])
    assert abs(e["steady"] - 0.03) < 1e-9
    assert abs(e["transient"] - 0.03 * max(r for t, r in exact if t >= 0.1)) < 1e-9
