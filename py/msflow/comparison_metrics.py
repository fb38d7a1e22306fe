"""Distance between two stress paths of ``scripts/compare_flowengine.py``: how far a run's pore-pressure and
mean-effective-stress curves are from a reference run's, over the strain range both cover.

    d_u  = RMS over axial strain of (u - u_ref) / confining
    d_p' = RMS over axial strain of (p' - p'_ref) / confining
    d    = sqrt((d_u^2 + d_p'^2) / 2)

The curves are interpolated linearly onto GRID_POINTS strains evenly spread over [0, the smaller of the two
largest strains reached]; runs that stopped early are compared over what they covered (and say so: ``upto``).
"""
import math

import numpy as np

GRID_POINTS = 200


def curve(run, key):
    """(axial strain, values of *key*) of a run, sorted by strain."""
    rows = run.get('rows') or []
    e = np.array([r['axial_strain'] for r in rows], dtype=float)
    v = np.array([r[key] for r in rows], dtype=float)
    order = np.argsort(e, kind='stable')
    return e[order], v[order]


def distance(run, ref, confining):
    """Dict with d_u, d_p, d (see the module docstring) and upto (the largest strain compared); NaN if the
    runs share no strain range or either curve is not finite."""
    nan = {'d_u': math.nan, 'd_p': math.nan, 'd': math.nan, 'upto': 0.0}
    if not run.get('rows') or not ref.get('rows'):
        return nan
    out = {}
    eu, u = curve(run, 'u')
    er, ur = curve(ref, 'u')
    upto = min(eu.max(), er.max())
    if upto <= 0:
        return nan
    grid = np.linspace(0.0, upto, GRID_POINTS)
    for key, name in (('u', 'd_u'), ('p_eff', 'd_p')):
        e1, v1 = curve(run, key)
        e2, v2 = curve(ref, key)
        if not (np.all(np.isfinite(v1)) and np.all(np.isfinite(v2))):
            return nan
        diff = (np.interp(grid, e1, v1) - np.interp(grid, e2, v2)) / confining
        out[name] = float(np.sqrt(np.mean(diff ** 2)))
    out['d'] = math.sqrt(0.5 * (out['d_u'] ** 2 + out['d_p'] ** 2))
    out['upto'] = float(upto)
    return out
