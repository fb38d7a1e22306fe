"""Targeting a specimen's void ratio: the search over the compaction friction that
:func:`msflow.specimen.prepare` runs, attempt after attempt, until the void ratio it targets (e0_cell, or e0_inner
with ``e_measure='inner'``) is near its target.

Every attempt prepares the specimen from the *same* random cloud (same seed), only the targeted knob (and,
as a last resort, the compaction rate) changing, so every attempt is a deterministic function of the seed
and of the previous attempts' results.  What one attempt does is the caller's (:func:`search`'s *attempt*);
here are the choice of the next knob value (:func:`next_knob`), when to stop, which attempt to keep
(:func:`best_of`) and the record of it all (:func:`record`).
"""
import math


def search(p, attempt, verbose=False):
    """Run attempts until one is within tolerance, or the search stops; return (the last attempt's specimen,
    the attempts' records, the reason the search stopped).

    *p*: the preparation parameters (:data:`msflow.specimen.DEFAULTS`: *target_knob*, *e_target*,
    *e_tolerance*, *max_attempts*, *knob_range*, *knob_slope*, *compaction_rate*, *fallback_rate_factor*).
    *attempt(k, q)*: prepares attempt *k* with parameters *q* (*p* with the knob and the compaction rate of
    this attempt) and returns (specimen, record), the record a dict with at least 'value' (the knob),
    'compaction_rate', 'e0' (the targeted void ratio), 'e0_cell', 'converged' and 'total_s'.  If the knob reaches a bound of *knob_range* with
    the target still out of reach, one more attempt is made there with *compaction_rate* times
    *fallback_rate_factor* (faster compaction leaves a looser packing)."""
    knob, tol, e_target = p['target_knob'], p['e_tolerance'], p['e_target']
    lo, hi = p['knob_range']
    attempts, tried = [], []
    x = p[knob]
    rate = p['compaction_rate']
    fallback = False
    for k in range(p['max_attempts']):
        q = dict(p)
        q[knob] = x
        q['compaction_rate'] = rate
        spec, a = attempt(k, q)
        attempts.append(a)
        e = a['e0']
        if verbose:
            print('  attempt %d: %s = %.4g, compaction_rate %.3g -> e0 (%s) %.3f (%.1f s)%s'
                  % (k, knob, x, rate, p['e_measure'], e, a['total_s'], '' if a['converged'] else ' NOT CONVERGED'),
                  flush=True)
        if abs(e - e_target) <= tol:
            return spec, attempts, 'within tolerance'
        if not a['converged']:
            return spec, attempts, 'attempt did not converge; targeting stopped'
        if fallback:
            return spec, attempts, 'out of reach: knob at its bound, also with compaction_rate %.3g' % rate
        tried.append((x, e))
        xn, why = next_knob(tried, e_target, lo, hi, p['knob_slope'])
        if xn is None:
            f = p['fallback_rate_factor'] if why.startswith('out of reach') else None
            if not f:
                return spec, attempts, why
            fallback = True
            x = hi if e < e_target else lo
            rate = p['compaction_rate'] * f
        else:
            x = xn
    return spec, attempts, 'max_attempts (%d) reached' % p['max_attempts']


def best_of(attempts, e_target):
    """The attempt whose targeted void ratio is nearest *e_target* (the first of equals)."""
    return min(attempts, key=lambda a: abs(a['e0'] - e_target))


def record(p, attempts, best, reason):
    """The search as kept in ``spec.params['targeting']`` (plain JSON)."""
    lo, hi = p['knob_range']
    within = abs(best['e0'] - p['e_target']) <= p['e_tolerance']
    return dict(
        knob=p['target_knob'], e_target=p['e_target'], e_measure=p['e_measure'], e_tolerance=p['e_tolerance'],
        knob_range=[lo, hi],
        attempts=[dict((kk, a[kk]) for kk in ('attempt', 'value', 'compaction_rate', 'e0', 'e0_cell', 'converged',
                                               'total_s'))
                  for a in attempts],
        chosen=best['attempt'], within_tolerance=bool(within),
        stop_reason=reason)


def next_knob(tried, e_target, lo, hi, slope):
    """Next value of the knob (compaction friction mu), or (None, reason) if there is none.

    e0_cell rises with mu, steeply near 0 and flattening above ~0.5 (doc/specimens.md), roughly
    linearly in sqrt(mu).  So the search runs in u = sqrt(mu): with one attempt, a step of
    (e_target - e) / *slope* (slope de/du measured over seeds); with more, a secant through the
    two attempts nearest the target, or regula falsi inside a bracket (an attempt below and one
    above the target), kept 10 % inside the bracket.  A knob at a bound of [*lo*, *hi*] whose
    attempt is still on the wrong side means the target is out of reach with this knob."""
    ulo, uhi = math.sqrt(lo), math.sqrt(hi)
    pts = [(math.sqrt(x), e) for x, e in tried]
    below = [pe for pe in pts if pe[1] < e_target]
    above = [pe for pe in pts if pe[1] > e_target]
    if below and above:
        a = max(below, key=lambda pe: pe[1])    # nearest from below
        b = min(above, key=lambda pe: pe[1])    # nearest from above
        if abs(b[0] - a[0]) < 1e-3:
            return None, 'bracket collapsed (knob %.4g): e0 is not a smooth function of the knob here' % (a[0] ** 2)
        if b[1] - a[1] > 1e-9:
            u = a[0] + (e_target - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
        else:
            u = 0.5 * (a[0] + b[0])
        u0, u1 = sorted((a[0], b[0]))
        u = min(max(u, u0 + 0.1 * (u1 - u0)), u1 - 0.1 * (u1 - u0))
        return u * u, None
    u_last, e_last = pts[-1]
    if len(pts) >= 2:
        (ua, ea), (ub, eb) = sorted(pts, key=lambda pe: abs(pe[1] - e_target))[:2]
        s = (eb - ea) / (ub - ua) if abs(ub - ua) > 1e-9 else 0.0
        if not s > 0.25 * slope:          # too flat, wrong sign or noise: fall back on the mean slope
            s = slope
        u = ua + (e_target - ea) / s
    else:
        u = u_last + (e_target - e_last) / slope
    if e_last < e_target and max(pu for pu, _ in pts) >= uhi - 1e-9:
        return None, ('out of reach: e0_cell %.3f < target %.3f at the largest knob value %.3g'
                      % (max(pe[1] for pe in pts), e_target, hi))
    if e_last > e_target and min(pu for pu, _ in pts) <= ulo + 1e-9:
        return None, ('out of reach: e0_cell %.3f > target %.3f at the smallest knob value %.3g'
                      % (min(pe[1] for pe in pts), e_target, lo))
    u = min(max(u, ulo), uhi)
    if any(abs(u - pu) < 1e-3 for pu, _ in pts):
        # a repeat would give the same specimen (deterministic): e0 is not monotone in the knob
        # here (noise of a few balls' rearrangements), so try the bound on the target's side
        u = uhi if e_last < e_target else ulo
        if any(abs(u - pu) < 1e-3 for pu, _ in pts):
            return None, 'no untried knob value left towards the target'
    return u * u, None
