"""The numbers the report derives from the measured results: distances to the references, costs over the dry
run's, noise floors, lateral-stress losses, the estimate of the full mode's duration.

:func:`analyse` returns a new results dict and leaves the one it is given unchanged, so that the report does not
depend on what was done with the results before.  Distances are :func:`msflow.comparison_metrics.distance`.
"""
import math

import numpy as np

from msflow import comparison_metrics as metrics
from msflow import specimen
from msflow.comparison_methods import EW_PAPER

from .lookup import AUTO, DRY, dry_repeat, find, has_rows, noise_run

#: The confining stress [Pa] of the runs that did not record theirs (``settings['confining']``).
CONFINING = specimen.CONFINING
#: A sample whose total lateral stress is off the confining stress by more than this share is a spike.
SPIKE_TOLERANCE = 0.05
#: A stable run whose total lateral stress left 20 kPa by more than this is marked 'BC lost'.
BC_LOST = 0.10
#: The strain of the full mode's shear runs, against which a reduced run's duration is scaled.
FULL_STRAIN = 0.10
#: Options that make a full-mode run a reduced one.
REDUCING_OPTIONS = ('--strain', '--scenes', '--map-steps', '--scaling')
_NO_DISTANCE = {'d_u': math.nan, 'd_p': math.nan, 'd': math.nan, 'upto': 0.0}


def analyse(results, msflow_ref, fe_ref):
    """A copy of *results* whose shear runs carry their distances to both references (``dist_msflow``,
    ``dist_flowengine``) and their cost over the dry run's (``x_dry``), and which names the references
    (``references``); *results* itself is left unchanged."""
    shear = {state: _analysed(runs, msflow_ref, fe_ref) for state, runs in results['shear'].items()}
    return dict(results, shear=shear, references={'msflow': msflow_ref, 'flowengine': fe_ref})


def _analysed(runs, msflow_ref, fe_ref):
    refs = {'msflow': find(runs, msflow_ref), 'flowengine': find(runs, fe_ref)}
    dry = dry_cost(runs)
    out = []
    for r in runs:
        extra = {'dist_' + name: _distance(r, ref) for name, ref in refs.items()}
        c = r.get('ns_per_ball_step')
        extra['x_dry'] = c / dry if (c and dry) else math.nan
        out.append(dict(r, **extra))
    return out


def _distance(run, ref):
    if ref is not None and ref.get('rows') and run.get('rows'):
        return metrics.distance(run, ref, confining(ref))
    return dict(_NO_DISTANCE)


def confining(run):
    """The confining stress [Pa] the run recorded, else :data:`CONFINING`."""
    return (run.get('settings') or {}).get('confining') or CONFINING


def dry_cost(runs):
    """The dry run's cost [ns per ball-step] among *runs*, or None."""
    dry = find(runs, DRY)
    return dry.get('ns_per_ball_step') if dry else None


def over(cost, floor):
    """*cost* over *floor*, NaN if either is missing or zero."""
    return cost / floor if (cost and floor) else math.nan


def noise_distance(runs):
    """The distance of the noise-floor control to msflow auto (a :func:`msflow.comparison_metrics.distance`
    dict), or None if either did not sample."""
    a, nz = find(runs, AUTO), noise_run(runs)
    if has_rows(a, nz):
        return metrics.distance(nz, a, confining(a))
    return None


def noise_floor(runs):
    """d of :func:`noise_distance`, or None."""
    dn = noise_distance(runs)
    return dn['d'] if dn is not None else None


def timing_noise(runs):
    """The repeated dry run's cost over the first one's, or None."""
    rep, dry = dry_repeat(runs), find(runs, DRY)
    if rep and dry and rep.get('ns_per_ball_step') and dry.get('ns_per_ball_step'):
        return rep['ns_per_ball_step'] / dry['ns_per_ball_step']
    return None


def matched_law_rms(run):
    """RMS over the samples of (u - Ew eps_v) / confining: how far a fluid run is from the closed cell's law."""
    ew = (run.get('settings') or {}).get('fluid_modulus') or run['method'].get('fluidModulus', EW_PAPER)
    res = [(row['u'] - ew * row['volumetric_strain']) / confining(run) for row in run['rows']]
    return float(np.sqrt(np.mean(np.square(res))))


def lateral_spikes(run, tolerance=SPIKE_TOLERANCE):
    """The samples after the first at which the total lateral stress was more than *tolerance* off the
    confining stress."""
    return [row for row in run['rows'][1:] if abs(row['sigma_lateral'] / confining(run) - 1.0) > tolerance]


def lost_lateral(cell):
    """Whether a stable map cell lost its lateral boundary condition."""
    return cell['status'] == 'stable' and (cell.get('lateral_error') or 0) > BC_LOST


def wall_stiffness_ratio(cell):
    """The fluid's over the contacts' stiffness on a side wall of a map cell, or None if either is missing."""
    w = cell.get('wall_stiffness') or {}
    if not w.get('contacts') or not w.get('fluid'):
        return None
    return w['fluid'] / w['contacts']


def shear_costs(data, method):
    """The finite costs over dry of the shear runs made with *method*, in every scene."""
    vals = [r.get('x_dry') for runs in data['shear'].values() for r in runs if r.get('method') == method]
    return [v for v in vals if v and math.isfinite(v)]


def map_failures(data, pred):
    """The map cells selected by *pred* that did not stay stable, or stayed stable but lost the lateral stress
    (their status then says so), and how many cells *pred* selects."""
    cells = [c for c in data['map_msflow'] + data['map_flowengine'] if pred(c)]
    bad = [c for c in cells if c['status'] != 'stable' or (c.get('lateral_error') or 0) > BC_LOST]
    bad = [dict(c, status='lateral stress lost (%.0f %%)' % (100 * c['lateral_error'])) if c['status'] == 'stable'
           else c for c in bad]
    return bad, len(cells)


def scaling_at(data, n):
    """The scaling measurement whose ball count is closest to *n* (in ratio)."""
    best = None
    for s in data['scaling']:
        if best is None or abs(math.log(s['balls'] / n)) < abs(math.log(best['balls'] / n)):
            best = s
    return best


def reduced(data):
    """Whether this full-mode run was reduced by an option."""
    return data['mode'] == 'full' and any(o in data.get('command', '') for o in REDUCING_OPTIONS)


def full_estimate_s(data, total_s):
    """The duration [s] of the full mode, estimated from a reduced run that took *total_s* by scaling its shear
    time by the strain."""
    return total_s + data['timings'].get('shear_s', 0) * (FULL_STRAIN / data['config']['strain'] - 1.0)


def per_ball_step_ns(seconds, steps, balls):
    """Seconds spent over *steps* DEM steps of *balls* balls, in ns per ball-step."""
    return 1e9 * seconds / steps / balls


def porosities(data):
    """The cell's porosity at the start of shear, per scene that recorded it."""
    return {s: runs[0].get('porosity0', math.nan) for s, runs in data['shear'].items()
            if runs and runs[0].get('porosity0')}
