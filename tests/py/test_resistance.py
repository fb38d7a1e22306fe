"""msflow.resistance: the CSR = a N^-b fit, its standard errors and the monotonicity check."""
import math

import numpy as np
import pytest

from msflow import resistance


def test_fit_recovers_an_exact_power_law():
    csr = np.array([0.1, 0.15, 0.2, 0.3] * 3)
    n = (csr / 0.4) ** (-1.0 / 0.25)  # CSR = 0.4 N^-0.25
    f = resistance.fit(csr, n)
    assert f['b'] == pytest.approx(0.25, rel=1e-10)
    assert f['a'] == pytest.approx(0.4, rel=1e-10)
    assert f['r2'] == pytest.approx(1.0)
    assert resistance.csr_at(f, 15) == pytest.approx(0.4 * 15 ** -0.25, rel=1e-10)


def test_fit_standard_error_matches_the_scatter_of_repeated_experiments():
    # 4 levels x 3 seeds, log10 N scattered by 0.1 (a factor 1.26): the reported b_se must match the spread of b
    # over many such campaigns to within the sampling error of a standard deviation from 12 points (~25 %)
    rng = np.random.default_rng(7)
    csr = np.repeat([0.1, 0.15, 0.2, 0.3], 3)
    true = (csr / 0.4) ** (-1.0 / 0.25)
    bs, ses = [], []
    for _ in range(3000):
        f = resistance.fit(csr, true * 10 ** rng.normal(0, 0.1, csr.size))
        bs.append(f['b'])
        ses.append(f['b_se'])
    assert np.median(bs) == pytest.approx(0.25, rel=0.02)
    assert np.median(ses) == pytest.approx(np.std(bs), rel=0.15)


def test_fit_needs_two_levels_and_reports_a_rising_curve():
    assert resistance.fit([0.2, 0.2, 0.2], [3, 4, 5]) is None
    assert resistance.fit([0.1, 0.2], [10, 3]) is None
    f = resistance.fit([0.1, 0.2, 0.3], [2, 5, 9])  # N_L rising with the CSR: no curve of this form
    assert f['b'] is None and f['beta'] > 0
    with pytest.raises(ValueError):
        resistance.fit([0.1, 0.2, 0.3], [0, 5, 9])


def _runs(table):
    return [{'csr': c, 'N_L': n, 'cycles_run': 100.0 if n is None else n} for c, n in table]


def test_levels_and_monotonic():
    runs = _runs([(0.1, None), (0.1, None), (0.2, 30.0), (0.2, 50.0), (0.3, 5.0), (0.3, 7.0)])
    t = resistance.levels(runs)
    assert [lv['csr'] for lv in t] == [0.1, 0.2, 0.3]
    assert t[0]['mean'] is None and t[0]['survived_to'] == 100.0 and t[0]['liquefied'] == 0
    assert t[1]['mean'] == 40.0 and t[2]['mean'] == 6.0
    assert resistance.monotonic(t) is True
    # a higher CSR taking more cycles on the mean
    assert resistance.monotonic(resistance.levels(_runs([(0.2, 5.0), (0.3, 8.0)]))) is False
    # a survivor above a level that liquefied within fewer cycles than the survivor ran
    assert resistance.monotonic(resistance.levels(_runs([(0.1, 20.0), (0.2, None)]))) is False
    # a level with one survivor and one liquefied run has no mean, but still bounds the levels below it
    t = resistance.levels(_runs([(0.1, None), (0.1, 60.0), (0.2, 9.0)]))
    assert t[0]['mean'] is None and t[0]['N_L'] == [60.0]
    assert resistance.monotonic(t) is True
    assert resistance.monotonic(t[:1]) is None


def test_the_achieved_amplitude_counts_the_cycles_before_liquefaction():
    cycles = [{'cycle': k, 'q_amplitude': a} for k, a in enumerate([3.9, 4.0, 4.1, 2.0, 1.0, None])]
    assert resistance.achieved_amplitude(cycles, 3.5) == pytest.approx(4.0)   # cycles 0-2 ended before 3.5
    assert resistance.achieved_amplitude(cycles, None) == pytest.approx(3.9)  # survived: every whole cycle
    assert resistance.achieved_amplitude(cycles, 0.4) == pytest.approx(3.9)   # within the first: that one
    assert resistance.achieved_amplitude([{'cycle': 0, 'q_amplitude': None}], 0.4) is None


def test_the_first_harmonic_ignores_a_drift_and_reads_the_lag():
    x = np.arange(40) / 40.0 + 3.0  # a fourth cycle, 40 rows
    q = 500.0 + 2000.0 * np.sin(2 * np.pi * (x - 0.1)) + 900.0 * (x - 3.0)
    a, lag = resistance.harmonic(x, q)
    assert a == pytest.approx(2000.0, rel=1e-9) and lag == pytest.approx(0.1, abs=1e-9)
    # projecting on the sine alone, as before, reads the drift as part of the amplitude
    w = 2 * np.pi * x
    naive = np.hypot(2 * np.mean(q * np.sin(w)), 2 * np.mean(q * np.cos(w)))
    assert abs(naive - 2000.0) > 100.0
    assert resistance.harmonic(x[:4], q[:4]) == (None, None)
