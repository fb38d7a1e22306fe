"""Errors against exact answers, for ``scripts/analytic_suite.py`` (doc/accuracy.md): pure functions of a run's
record, the same for msflow and FlowEngine.

Terzaghi's consolidation (one drained face, a load step *step* on a layer of constrained modulus M and fluid
stiffness M_f). The fluid first carries u0 = M_f / (M + M_f) x step; the degree of consolidation is read
two ways:

* from the mean excess pressure, U_p = 1 - mean(u) / u0;
* from the settlement, U_s = (s - s0) / (s_inf - s0), with the strain s = (h0 - h) / h0, the undrained
  strain s0 = step / (M + M_f) at once and the drained one s_inf = step / M at the end (in one dimension the
  effective stress is step - u, and the skeleton strains as (step - mean u) / M).

Terzaghi's U(T_v) = 1 - mean(u)/u0 of :func:`msflow.terzaghi.meanPressure` is the target of both. A run whose
skeleton lags (inertia, a servo) settles later than its pressure falls: U_s then trails U_p.
"""
import math

import numpy as np

from . import mandel, terzaghi


def _bisect(f, lo, hi, iterations=80):
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) > 0 else (lo, mid)
    return 0.5 * (lo + hi)


#: Terzaghi's T_v at which the mean excess pressure has halved (0.197).
T50 = _bisect(lambda T: terzaghi.meanPressure(T) - 0.5, 1e-4, 2.0)


def _last_crossing(x, y, level):
    """The x from which y stays at or above *level*, by linear interpolation (the first x if it always does);
    nan if it ends below. A load step's first readings, before the pressure has built up, and the dynamic
    swing after it can cross the level early: the last crossing is when the consolidation is half done for good."""
    below = [k for k in range(len(y)) if y[k] < level]
    if not below:
        return float(x[0]) if len(x) else math.nan
    k = below[-1]
    if k == len(y) - 1:
        return math.nan
    return float(x[k] + (level - y[k]) * (x[k + 1] - x[k]) / (y[k + 1] - y[k]))


def terzaghi_errors(history, step, modulus, stiffness, h0, window=(0.05, 1.0), checks=(0.2, 0.5, 1.0)):
    """A dict of the errors of a consolidation record *history*, rows (T_v, bottom u, mean u, height) as
    :func:`msflow.consolidation.run` returns them, *step* the load [Pa], *modulus* M and *stiffness* M_f [Pa],
    *h0* the height at the load step:

    * ``U_mean`` and ``U_settlement``: the largest |U - U_Terzaghi| over T_v in *window*, U from the mean
      pressure and from the settlement (module docstring);
    * ``bottom``: {T_v: (u / step, Terzaghi's u / step)} for the bottom tenth at the T_v of *checks* (the
      first record at or after each), and ``bottom_error`` the largest distance of the two, over the step;
    * ``t50``: the T_v from which U from the mean pressure stays at or above 0.5, over Terzaghi's (:data:`T50`);
    * ``oscillation``: the largest rise of the mean pressure above its lowest value so far after T_v 0.01,
      over the step (a mean that decays as Terzaghi's never rises)."""
    rows = np.array(history, dtype=float)
    if len(rows) == 0:
        return dict(U_mean=math.nan, U_settlement=math.nan, bottom={}, bottom_error=math.nan, t50=math.nan,
                    oscillation=math.nan)
    T, bottom, mean, height = rows.T
    u0 = terzaghi.initialRatio(modulus, stiffness) * step
    exact = np.array([1 - terzaghi.meanPressure(t) for t in T])
    fromPressure = 1 - mean / u0
    s0, sInf = step / (modulus + stiffness), step / modulus
    fromSettlement = ((h0 - height) / h0 - s0) / (sInf - s0)
    inside = (T >= window[0]) & (T <= window[1])
    atChecks = {}
    for c in checks:
        k = np.searchsorted(T, c)
        if k < len(T):
            atChecks[c] = (float(bottom[k] / step), terzaghi.slabPressure(0.9, 1.0, float(T[k])) * u0 / step)
    late = T > 0.01
    rise = mean[late] - np.minimum.accumulate(mean[late]) if late.any() else np.array([math.nan])
    return dict(U_mean=float(np.max(np.abs(fromPressure - exact)[inside])) if inside.any() else math.nan,
                U_settlement=float(np.max(np.abs(fromSettlement - exact)[inside])) if inside.any() else math.nan,
                bottom=atChecks,
                bottom_error=max((abs(a - b) for a, b in atChecks.values()), default=math.nan),
                t50=_last_crossing(T, fromPressure, 0.5) / T50,
                oscillation=float(np.max(rise)) / step)


def skempton_error(b, formula):
    """|B / formula - 1|: Skempton's B against the method's own formula."""
    return abs(b / formula - 1)


def roundoff_share(error, perturbed):
    """How far an error moved when the input moved by round-off, over the error itself: a figure that is not
    chaotic moves by a tiny share of itself (the suite's check: below 1 %)."""
    return abs(perturbed - error) / abs(error) if error else math.nan


def drainage_sweep(permeabilities, pressures, undrained, tolerance=0.0):
    """The drainage sweep's measures: *pressures* [Pa] at the end of the same shear at *permeabilities* [m/s],
    over the closed cell's *undrained* one. A partly drained specimen's pore pressure lies between the undrained
    one and 0 and falls as drainage speeds up, so the ratios, in order of permeability, must not rise (by more
    than *tolerance*). Returns the ratios in that order, whether they fall monotonically, and how far the least
    permeable is from 1 and the most permeable from 0."""
    order = np.argsort(permeabilities)
    ratios = [float(pressures[k]) / undrained for k in order]
    return dict(ratios=ratios, monotonic=all(b <= a + tolerance for a, b in zip(ratios, ratios[1:])),
                undrained_end=abs(ratios[0] - 1) if ratios else math.nan,
                drained_end=abs(ratios[-1]) if ratios else math.nan)


def mandel_errors(history, nu, nuU, early=0.005):
    """Mandel's case (:mod:`msflow.mandel`), from rows (T, centre p / p0, ...): *ratio*, the largest centre pressure
    over p0 from T = *early* on (the load step's wave passed), and *time*, the T at which it is reached, each
    beside Mandel's (*exact_ratio*, *exact_time*); *ratio_early*, the same peak over the centre's pressure at the
    first reading at or after T = *early* (the measured start); and *curve*, the largest |centre / p0 - Mandel's|
    over T 0.01-1. NaN where the record ends before T = *early* (a run stopped early)."""
    rows = np.array(history, dtype=float).reshape(-1, 3)
    exactRatio, exactTime = mandel.peak(nu, nuU, upTo=1.0, points=1000)
    T, centre = rows[:, 0], rows[:, 1]
    start = int(np.searchsorted(T, early))
    if start >= len(T):
        return dict(ratio=math.nan, time=math.nan, ratio_early=math.nan, curve=math.nan, exact_ratio=exactRatio,
                    exact_time=exactTime)
    k = start + int(np.argmax(centre[start:]))
    inside = (T >= 0.01) & (T <= 1.0)
    exact = np.array([mandel.centreRatio(t, nu, nuU, terms=80) for t in T[inside]])
    return dict(ratio=float(centre[k]), time=float(T[k]), exact_ratio=exactRatio, exact_time=exactTime,
                ratio_early=float(centre[k] / centre[start]),
                curve=float(np.max(np.abs(centre[inside] - exact))) if inside.any() else math.nan)
