"""msflow.accuracy: the suite's error measures, on consolidation records made from Terzaghi's solution."""
import math

import numpy as np
import pytest

from msflow import accuracy, terzaghi

STEP, M, MF, H0 = 1e3, 4e6, 8e6, 0.2


def record(shiftU=0.0, lagU=0.0, wiggle=0.0):
    """(T_v, bottom u, mean u, height) of an exact consolidation, its U shifted by *shiftU* in the mean
    pressure and lagging by *lagU* in the settlement; *wiggle* adds a mean-pressure bump of that share of the
    step at T_v 0.3."""
    u0 = terzaghi.initialRatio(M, MF) * STEP
    s0, sInf = STEP / (M + MF), STEP / M
    rows = []
    for T in np.linspace(0.001, 1.2, 600):
        U = 1 - terzaghi.meanPressure(T)
        mean = (1 - (U + shiftU)) * u0 + (wiggle * STEP if abs(T - 0.3) < 0.01 else 0.0)
        strain = s0 + (U - lagU) * (sInf - s0)
        rows.append((T, terzaghi.slabPressure(0.9, 1.0, T) * u0, mean, H0 * (1 - strain)))
    return rows


def test_an_exact_record_has_no_error():
    e = accuracy.terzaghi_errors(record(), STEP, M, MF, H0)
    assert e["U_mean"] < 1e-9 and e["U_settlement"] < 1e-9
    assert e["bottom_error"] < 0.01  # the first record past each check time, 0.002 in T_v apart
    assert e["t50"] == pytest.approx(1.0, abs=0.01)
    assert e["oscillation"] < 1e-9


def test_errors_are_the_shifts_put_in():
    e = accuracy.terzaghi_errors(record(shiftU=0.03, lagU=0.1, wiggle=0.05), STEP, M, MF, H0)
    # the bump raises the mean pressure, so it lowers U by 0.05 step / u0, against the shift's +0.03
    assert e["U_mean"] == pytest.approx(abs(0.03 - 0.05 / terzaghi.initialRatio(M, MF)), rel=1e-6)
    assert e["U_settlement"] == pytest.approx(0.1, rel=1e-6)
    assert e["oscillation"] == pytest.approx(0.05, rel=0.05)


def test_t50_is_when_the_mean_has_halved_for_good():
    rows = record()
    u0 = terzaghi.initialRatio(M, MF) * STEP
    early = [(T, b, 0.3 * u0 if T < 0.01 else m, h) for T, b, m, h in rows]  # the step not yet felt at first
    assert accuracy.terzaghi_errors(early, STEP, M, MF, H0)["t50"] == pytest.approx(1.0, abs=0.01)


def test_t50_of_terzaghi_is_the_textbook_value():
    assert accuracy.T50 == pytest.approx(0.1967, abs=2e-4)


def test_skempton_and_roundoff():
    assert accuracy.skempton_error(0.98, 1.0) == pytest.approx(0.02)
    assert accuracy.roundoff_share(0.1, 0.1001) == pytest.approx(1e-3)
    assert math.isnan(accuracy.roundoff_share(0.0, 0.1))


def test_an_empty_record_gives_nan_not_an_error():
    e = accuracy.terzaghi_errors([], STEP, M, MF, H0)
    assert math.isnan(e["U_mean"]) and e["bottom"] == {}


def test_drainage_sweep_orders_by_permeability_and_flags_a_rise():
    ks, us = [1e-3, 1e-7, 1e-5], [100.0, 990.0, 600.0]
    e = accuracy.drainage_sweep(ks, us, 1000.0)
    assert e["ratios"] == [0.99, 0.6, 0.1] and e["monotonic"]
    assert abs(e["undrained_end"] - 0.01) < 1e-12 and abs(e["drained_end"] - 0.1) < 1e-12
    assert not accuracy.drainage_sweep(ks, [100.0, 990.0, 50.0], 1000.0)["monotonic"]
    assert accuracy.drainage_sweep(ks, [100.0, 990.0, 95.0], 1000.0, tolerance=0.01)["monotonic"]


def test_mandel_errors_of_an_exact_record_and_of_a_run_stopped_early():
    from msflow import mandel
    nu, nuU = 0.2, 0.5
    T = np.linspace(0.001, 0.6, 600)
    record = [(t, mandel.centreRatio(t, nu, nuU, terms=80), 0.0) for t in T]
    e = accuracy.mandel_errors(record, nu, nuU)
    assert abs(e["ratio"] - e["exact_ratio"]) < 2e-3 and abs(e["time"] - e["exact_time"]) < 5e-3
    assert e["curve"] < 1e-9 and abs(e["exact_ratio"] - 1.107) < 2e-3
    stopped = accuracy.mandel_errors(record[:2], nu, nuU)  # ends at T 0.002, before the early reading
    assert math.isnan(stopped["ratio"]) and math.isnan(stopped["curve"])
    assert math.isnan(accuracy.mandel_errors([], nu, nuU)["ratio"])
