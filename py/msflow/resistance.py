"""The liquefaction resistance curve: cycles to liquefaction N_L against the cyclic stress ratio CSR.

Laboratory sands and constant-volume DEM (Nguyen, Rahman and Fourie 2021) follow CSR = a N_L^-b, b about
0.2-0.35: a straight line in log-log axes. Each run of :mod:`msflow.cyclic` gives one N_L at its CSR, or
none when it survives ``--max-cycles`` (censored: N_L is larger than the cycles run).

The fit is of log N_L on log CSR, log N_L = alpha + beta log CSR, so b = -1 / beta and a = 10^(-alpha / beta):
the CSR is what the test sets, N_L what scatters from seed to seed, so the CSR is the regressor. The
standard errors of b and of log10 a come from the least-squares covariance by the delta method; censored
runs are left out of the fit (they only say that the curve passes above their point) and reported apart.
"""
import math

import numpy as np

#: r_u = u / sigma3' at liquefaction, msflow.cyclic's first criterion (here for the scripts that read its runs
#: without YADE)
RU_LIQUEFIED = 0.95

#: The first harmonic of each load shape of amplitude 1 (a triangle's is 8 / pi^2): what a deviator that follows
#: the load exactly has at the load's frequency
SHAPE_HARMONIC = {'sine': 1.0, 'triangle': 8.0 / math.pi ** 2}


def fit(csr, cycles):
    """CSR = a N^-b through the points (*csr*, *cycles*), N > 0: a dict with ``a``, ``b``, their standard
    errors ``b_se`` and ``log10_a_se``, ``r2`` (of log N on log CSR), ``points`` and ``scatter`` (the standard
    deviation of log10 N about the line). None when fewer than three points or fewer than two CSR levels."""
    csr, cycles = np.asarray(csr, float), np.asarray(cycles, float)
    if not (np.all(np.isfinite(csr)) and np.all(np.isfinite(cycles)) and np.all(csr > 0) and np.all(cycles > 0)):
        raise ValueError('resistance.fit: CSR and N_L must be positive and finite')
    x, y = np.log10(csr), np.log10(cycles)
    if len(x) < 3 or len(np.unique(x)) < 2:
        return None
    design = np.column_stack([np.ones_like(x), x])
    (alpha, beta), res, _, _ = np.linalg.lstsq(design, y, rcond=None)
    dof = len(x) - 2
    resid = y - design @ np.array([alpha, beta])
    s2 = float(resid @ resid) / dof if dof > 0 else math.nan
    cov = s2 * np.linalg.inv(design.T @ design)
    total = float(((y - y.mean()) ** 2).sum())
    r2 = 1.0 - float(resid @ resid) / total if total > 0 else 1.0
    if beta >= 0:
        # N_L not falling with the CSR: no resistance curve of this form
        return {'a': None, 'b': None, 'b_se': None, 'log10_a_se': None, 'beta': float(beta), 'r2': r2,
                'points': len(x), 'scatter': math.sqrt(s2) if s2 == s2 else None}
    b = -1.0 / beta
    # log10 a = -alpha / beta; gradient with respect to (alpha, beta): (-1 / beta, alpha / beta^2)
    g_a = np.array([-1.0 / beta, alpha / beta ** 2])
    g_b = np.array([0.0, 1.0 / beta ** 2])
    return {'a': float(10 ** (-alpha / beta)), 'b': float(b), 'b_se': float(math.sqrt(g_b @ cov @ g_b)),
            'log10_a_se': float(math.sqrt(g_a @ cov @ g_a)), 'beta': float(beta), 'r2': r2, 'points': len(x),
            'scatter': math.sqrt(s2)}


def levels(runs):
    """Per CSR level, in increasing CSR, from *runs* (dicts with ``csr`` and ``N_L``, None when not
    liquefied, and ``cycles_run``): ``csr``, ``runs``, ``liquefied`` (count), ``N_L`` (the liquefied runs'
    values), ``mean`` (their mean when every run liquefied, else None) and ``survived_to`` (the fewest cycles
    a surviving run ran, None if none survived)."""
    out = []
    for c in sorted({float(r['csr']) for r in runs}):
        rs = [r for r in runs if float(r['csr']) == c]
        n = [float(r['N_L']) for r in rs if r['N_L'] is not None]
        survived = [float(r['cycles_run']) for r in rs if r['N_L'] is None]
        out.append({'csr': c, 'runs': len(rs), 'liquefied': len(n), 'N_L': n,
                    'mean': float(np.mean(n)) if n and not survived else None,
                    'survived_to': min(survived) if survived else None})
    return out


def monotonic(table):
    """True when N_L falls as the CSR rises through the :func:`levels` *table*: the means of the fully
    liquefied levels strictly decrease with the CSR, and every level with a survivor lies below (in CSR)
    every fully liquefied one whose mean is under the survivor's cycles. None with fewer than two levels."""
    if len(table) < 2:
        return None
    means = [(lv['csr'], lv['mean']) for lv in table if lv['mean'] is not None]
    if any(m2 >= m1 for (_, m1), (_, m2) in zip(means, means[1:])):
        return False
    for lv in table:
        if lv['survived_to'] is None:
            continue
        if any(c < lv['csr'] and m < lv['survived_to'] for c, m in means):
            return False
    return True


def csr_at(fitted, n):
    """The CSR the fitted curve gives at *n* cycles (e.g. 15, the resistance usually quoted), or None."""
    if not fitted or fitted.get('a') is None:
        return None
    return fitted['a'] * n ** -fitted['b']


def achieved_amplitude(cycles, first_liquefied):
    """The deviator the platen achieved, as the median first harmonic (``q_amplitude``) of the *cycles* (dicts
    with ``cycle``, counted from 0, and ``q_amplitude``, None for a cut cycle) that ended before
    *first_liquefied* (the cycle of the first liquefaction criterion, None if neither was met): the CSR a
    specimen was loaded at on its way to liquefaction. Once liquefied it can no longer carry q_cyc, whatever
    the servo does, so those cycles do not count; a specimen that liquefied within its first cycle has only
    that one. None when no cycle has a harmonic."""
    whole = [c for c in cycles if c.get('q_amplitude') is not None]
    if first_liquefied is not None:
        before = [c for c in whole if c['cycle'] + 1 <= first_liquefied]
        whole = before or [c for c in whole if c['cycle'] == 0]
    return float(np.median([c['q_amplitude'] for c in whole])) if whole else None


def harmonic(phases, values):
    """(amplitude, lag [cycles]) of the first harmonic of *values* sampled at *phases* (cycles, evenly spaced
    over whole cycles): the part of a measured deviator that follows the load q_cyc sin(2 pi phase), fitted
    with a mean and a linear drift. Unlike the peaks, it is not moved by the servo's spikes of a step or two,
    nor by a drift."""
    x = np.asarray(phases, float)
    v = np.asarray(values, float)
    if len(v) < 5:
        return None, None
    # least squares on a mean, a drift and the harmonic together: over a cycle a drift projects on the sine
    w = 2.0 * math.pi * x
    (_, _, s, c), _, _, _ = np.linalg.lstsq(np.column_stack([np.ones_like(x), x - x.mean(), np.sin(w), np.cos(w)]),
                                            v, rcond=None)
    return float(math.hypot(s, c)), float(math.atan2(-c, s) / (2.0 * math.pi))


def cycle_amplitudes(phases, deviator, shape_harmonic=1.0):
    """[{'cycle', 'q_amplitude'}] of each whole cycle of a history (*phases* in cycles since the load started,
    *deviator* [Pa]): its :func:`harmonic` over the load shape's (*shape_harmonic*), as msflow.cyclic's
    cycles.csv has them, for :func:`achieved_amplitude`."""
    x, v = np.asarray(phases, float), np.asarray(deviator, float)
    out = []
    for k in range(int(np.floor(x.max())) if len(x) else 0):
        m = (x >= k) & (x < k + 1)
        a, _ = harmonic(x[m], v[m]) if m.sum() >= 8 else (None, None)
        out.append({'cycle': k, 'q_amplitude': None if a is None else a / shape_harmonic})
    return out
