"""Ball sizes of a specimen: one radius, a uniform spread, or a particle-size distribution (a grading curve).

A grading is given as YADE's ``makeCloud`` takes it: sieve sizes (particle *diameters*, increasing) and the
cumulative mass fraction passing each, from 0 to 1 (``psdSizes``, ``psdCumm``). Between two sieves the
diameter is taken linear in the passing fraction. Ball counts sample that curve by *number*: a mass
(volume) fraction dF of diameter d holds dF / d^3 balls, so the curve is turned into a number distribution
before sampling, which gives a cloud whose mass grading is the one asked for (as makeCloud's does).
"""
import math

import numpy as np


def check_psd(sizes, cumm):
    """(sizes, cumm) as float arrays; ValueError naming the fault when they are no grading curve."""
    d, f = np.asarray(sizes, float), np.asarray(cumm, float)
    if d.ndim != 1 or d.shape != f.shape or len(d) < 2:
        raise ValueError("psd: sizes and passing fractions must be two lists of the same length, at least 2")
    if not (np.all(np.isfinite(d)) and np.all(d > 0) and np.all(np.diff(d) > 0)):
        raise ValueError(f"psd: sieve sizes must be positive and increasing, got {d.tolist()}")
    if not (np.all(np.diff(f) >= 0) and f[0] == 0 and f[-1] == 1):
        raise ValueError(f"psd: passing fractions must rise from 0 to 1, got {f.tolist()}")
    return d, f


def _segments(d, f, power):
    """Per sieve interval: integral of d^power dF with d linear in F (the interval's contribution)."""
    d0, d1, df = d[:-1], d[1:], np.diff(f)
    with np.errstate(divide="ignore", invalid="ignore"):
        p = power + 1
        mean = np.where(np.isclose(d1, d0), d0 ** power, (d1 ** p - d0 ** p) / (p * (d1 - d0)))
    return df * mean


def sample_radii(rng, count, r_mean=None, spread=0.0, psd=None):
    """*count* radii [m]: from the grading *psd* (sizes, cumm), else uniform in r_mean (1 +- spread)."""
    if psd is None:
        if spread <= 0:
            return np.full(count, r_mean)
        return r_mean * (1.0 + spread * (2.0 * rng.random(count) - 1.0))
    d, f = check_psd(*psd)
    # Number weight of each interval: its mass fraction over the mean d^3 in it; within an interval the
    # diameter is drawn from the mass-linear law and accepted with probability (d_min / d)^3.
    number = _segments(d, f, -3)
    number = number / number.sum()
    out = np.empty(count)
    k = rng.choice(len(number), size=count, p=number)
    for i in range(count):
        lo, hi = d[k[i]], d[k[i] + 1]
        while True:
            x = lo + (hi - lo) * rng.random()
            if rng.random() <= (lo / x) ** 3:
                break
        out[i] = 0.5 * x
    return out


def mean_ball_volume(r_mean=None, spread=0.0, psd=None):
    """Mean volume [m^3] of a ball drawn as :func:`sample_radii` draws them."""
    if psd is None:
        return 4.0 / 3.0 * math.pi * r_mean ** 3 * (1.0 + spread * spread)
    d, f = check_psd(*psd)
    number = _segments(d, f, -3)
    # by number: E[d^3] = (mass per ball) = sum dF / sum dF/d^3
    return math.pi / 6.0 * float(np.diff(f).sum() / number.sum())


def parse_psd(text):
    """'0.004,0.005,0.008:0,0.3,1' (diameters [m] : passing fractions) -> (sizes, cumm)."""
    try:
        sizes, cumm = text.split(":")
        return check_psd([float(x) for x in sizes.split(",")], [float(x) for x in cumm.split(",")])
    except ValueError as err:
        raise ValueError(f"--psd: expected 'd1,d2,...:f1,f2,...' (diameters in m, passing fractions 0..1): {err}") from None
