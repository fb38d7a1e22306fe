"""Telling methods apart on a chaotic shear: replicas, their spread, and distances in units of that spread.

An undrained shear of a few hundred balls is chaotic: two runs that differ by round-off, or by moving every ball
by 1e-9 m, follow different paths after a few tenths of a percent of strain (doc/validation.md). One run per
method then cannot say which of two methods is nearer a third. So each method is run as an ensemble of n
replicas that differ only by such a perturbation, and each replica's stress path is one vector

    x = (u(e_1), ..., u(e_G), p'(e_1), ..., p'(e_G)) / sigma_3

on a common grid of G axial strains e_g (:func:`on_grid`). For two methods A and B, with replica means m_A, m_B
and standard deviations s_A, s_B (ddof 1) at each entry of x, and the pooled standard deviation

    s_p^2 = ((n_A - 1) s_A^2 + (n_B - 1) s_B^2) / (n_A + n_B - 2),

the distance is d = RMS(m_A - m_B), the same measure as :mod:`msflow.comparison_metrics` applies to two single
runs, and the separation is z = d / RMS(s_p): the distance in pooled replica standard deviations
(:func:`separation`). Two ensembles drawn from one distribution give z near sqrt(1 / n_A + 1 / n_B) (0.5 for
n = 8), since their means differ by round-off of that size; z >= 2 means that the two methods' mean paths are
further apart than two replicas of either typically are: a difference no replica of the chaos explains
(:data:`SIGNIFICANT`). Between sqrt(1 / n_A + 1 / n_B) x 2 and 2 the means differ by more than twice their
standard error, but single runs of the two overlap.
"""
import math

import numpy as np

#: z from which two methods are called distinguishable: two pooled replica standard deviations.
SIGNIFICANT = 2.0
GRID_POINTS = 200


def on_grid(curves, upto=None, points=GRID_POINTS):
    """(grid, matrix): each of *curves*, a sequence of (strain, value) arrays, interpolated linearly onto *points*
    strains from 0 to *upto* (default the smallest final strain among them); one row per curve."""
    curves = [(np.asarray(e, float), np.asarray(v, float)) for e, v in curves]
    if not curves:
        raise ValueError("on_grid: no curves")
    if upto is None:
        upto = min(float(e.max()) for e, _ in curves)
    if not upto > 0:
        raise ValueError("on_grid: the curves share no strain range")
    grid = np.linspace(0.0, upto, points)
    rows = []
    for e, v in curves:
        order = np.argsort(e, kind="stable")
        rows.append(np.interp(grid, e[order], v[order]))
    return grid, np.array(rows)


def pooled_std(a, b):
    """The pooled standard deviation of replica matrices *a* and *b* (rows replicas), entry by entry."""
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    na, nb = len(a), len(b)
    if na < 2 or nb < 2:
        raise ValueError("pooled_std: each ensemble needs at least 2 replicas")
    return np.sqrt(((na - 1) * a.var(axis=0, ddof=1) + (nb - 1) * b.var(axis=0, ddof=1)) / (na + nb - 2))


def rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


def separation(a, b):
    """How far apart ensembles *a* and *b* (replica matrices, rows replicas, the same columns) are: dict of d (RMS
    of the difference of their means), spread (RMS of the pooled standard deviation), z = d / spread and
    chance_z = sqrt(1 / n_a + 1 / n_b), the z two ensembles of one distribution give."""
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    if a.shape[1] != b.shape[1]:
        raise ValueError("separation: the ensembles have different grids")
    d = rms(a.mean(axis=0) - b.mean(axis=0))
    spread = rms(pooled_std(a, b))
    return dict(d=d, spread=spread, z=d / spread if spread > 0 else (0.0 if d == 0 else math.inf),
                chance_z=math.sqrt(1.0 / len(a) + 1.0 / len(b)))


def verdict(z, chance_z):
    """'distinguishable' (z >= 2), 'means differ' (z >= 2 chance_z: beyond twice the standard error of the
    means, but the ensembles overlap) or 'indistinguishable'."""
    if z >= SIGNIFICANT:
        return "distinguishable"
    if z >= SIGNIFICANT * chance_z:
        return "means differ"
    return "indistinguishable"


def replica_vectors(runs, confining, upto=None, points=GRID_POINTS):
    """The stress-path vectors x (module docstring) of *runs*, each a sequence of (axial strain, u, p', ...)
    rows, on one grid up to *upto* (default the smallest final strain among them): (grid, matrix)."""
    us = [([r[0] for r in run], [r[1] / confining for r in run]) for run in runs]
    ps = [([r[0] for r in run], [r[2] / confining for r in run]) for run in runs]
    if upto is None:
        upto = min(max(r[0] for r in run) for run in runs)
    grid, u = on_grid(us, upto, points)
    _, p = on_grid(ps, upto, points)
    return grid, np.hstack([u, p])
