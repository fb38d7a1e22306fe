"""The section on the issue's targets (:func:`targets`): each target measured by one function (its numbers and
whether it is met: True, False, or None when the measurement cannot decide) and said by another."""
import math

from .analysis import FULL_STRAIN, full_estimate_s, lost_lateral, noise_floor, per_ball_step_ns, reduced, scaling_at
from .fmt import f, table
from .lookup import AUTO, DRY, FLOWENGINE_DEFAULT, find, has_rows
from .maps import stiffness_ratio_text

RESULT_WORDS = {True: 'met', False: '**missed**', None: 'undecided'}
#: The box size of the added-cost target, and the share of FlowEngine's added cost auto may add.
COST_BALLS, COST_SHARE = 2000, 0.1
COST_TARGET = 'auto adds <= 1/10 of FlowEngine\'s added cost (2,000 balls)'
#: How long each mode may take [s].
TIME_LIMITS = {'full': 3600, 'quick': 300}


def targets(data, out):
    """One row per target: its name, whether it was met, and what was measured."""
    rows = [[n, RESULT_WORDS[m], t] for n, m, t in measured(data)]
    return '\n'.join(['## Targets\n', table(['target', 'result', 'measured'], rows) + '\n']), []


def measured(data):
    """(name, met, text) of every target that was measured, in the report's order."""
    out = []
    box = added_cost(data)
    if box is not None:
        out.append(added_cost_text(box))
    long_runs = long_run_costs(data)
    if long_runs['scenes']:
        out.append(long_run_text(long_runs))
    for state, runs in data['shear'].items():
        m = distance_to_finest(runs)
        if m is not None:
            out.append(distance_text(state, m))
    cells = [c for c in data['map_msflow'] if c['method'].get('mode', 'auto') == 'auto']
    if cells:
        out.append(auto_map_text(cells))
    out.append(duration_text(data))
    return out


def added_cost(data):
    """On the scaling box closest to 2,000 balls: what auto and FlowEngine default add to the dry cost; None if
    no box was measured, without 'x_auto' if a run is missing."""
    s = scaling_at(data, COST_BALLS) if data['scaling'] else None
    if s is None:
        return None
    dry, auto, fe = (find(s['runs'], m) for m in (DRY, AUTO, FLOWENGINE_DEFAULT))
    if not (dry and auto and fe and all(r.get('ns_per_ball_step') for r in (dry, auto, fe))):
        return {'box': s}
    d = dry['ns_per_ball_step']
    add_auto, add_fe = auto['ns_per_ball_step'] / d - 1.0, fe['ns_per_ball_step'] / d - 1.0
    eng = fe.get('engines_ns') or {}
    return {'box': s, 'auto': auto, 'x_auto': auto['ns_per_ball_step'] / d, 'x_fe': fe['ns_per_ball_step'] / d,
            'add_auto': add_auto, 'add_fe': add_fe, 'ratio': add_auto / add_fe if add_fe > 0 else math.nan,
            'met': add_auto <= COST_SHARE * add_fe if add_auto >= 0 else None,
            'fe_share': 100.0 * eng['flow'] / max(sum(eng.values()), 1) if eng.get('flow') else None}


def added_cost_text(m):
    s = m['box']
    if 'x_auto' not in m:
        return COST_TARGET, None, 'not measured: a run is missing at %d balls' % s['balls']
    auto = m['auto']
    txt = ('on the %d-ball box, msflow auto (%s, every %s) costs %.3f x dry (adds %+.1f %%), FlowEngine default '
           '%.2f x dry (adds %+.0f %%): msflow adds %.3g of what FlowEngine adds (target <= %g)'
           % (s['balls'], auto.get('chosen_mode'), auto.get('chosen_every'), m['x_auto'], 100 * m['add_auto'],
              m['x_fe'], 100 * m['add_fe'], m['ratio'], COST_SHARE))
    if m['met'] is None:
        txt += ('; auto measured cheaper than dry: the timing noise of these short runs on this machine '
                'exceeds the cost auto adds, so this measurement does not decide the target')
    elif not m['met']:
        txt += '; missed by a factor %.2f' % (m['add_auto'] / (COST_SHARE * m['add_fe'])) + _where_time(auto, s)
    if m['fe_share'] is not None:
        txt += '; FlowEngine itself took %.0f %% of its run (YADE engine timing)' % m['fe_share']
    return COST_TARGET, m['met'], txt


def _where_time(run, s):
    """Where auto's time went on the box *s*: msflow's own split, and the YADE engines."""
    t = run.get('timers') or {}
    steps = s.get('steps') or 1
    n = s['balls']
    parts = ['%s %.0f ns/ball-step' % (k, per_ball_step_ns(t[k], steps, n)) for k in ('gather', 'core', 'scatter')
             if k in t]
    eng = run.get('engines_ns') or {}
    yade = sum(v for k, v in eng.items() if k != 'fluid')
    if eng:
        parts.append('YADE engines %.0f ns/ball-step' % (yade / steps / n))
    return ' (where the time goes: ' + ', '.join(parts) + ')' if parts else ''


def long_run_costs(data):
    """In the shear runs of each scene: what auto and FlowEngine default add to the dry cost, and their ratio."""
    scenes, ratios = [], []
    for state, runs in data['shear'].items():
        dry, auto, fe = find(runs, DRY), find(runs, AUTO), find(runs, FLOWENGINE_DEFAULT)
        if dry and auto and fe and all(r.get('x_dry') and math.isfinite(r['x_dry']) for r in (auto, fe)):
            scenes.append({'scene': state, 'auto': auto, 'add_auto': auto['x_dry'] - 1, 'add_fe': fe['x_dry'] - 1})
        if auto and fe and auto.get('x_dry') and fe.get('x_dry'):
            ratios.append((auto['x_dry'] - 1) / (fe['x_dry'] - 1))
    return {'scenes': scenes, 'ratios': ratios,
            'met': all(x <= COST_SHARE for x in ratios) if ratios else None}


def long_run_text(m):
    text = '; '.join('%s (%d balls, %s steps): auto adds %+.0f %%, FlowEngine default %+.0f %%, ratio %.3g'
                     % (s['scene'], s['auto'].get('balls', 0), s['auto'].get('steps'), 100 * s['add_auto'],
                        100 * s['add_fe'], s['add_auto'] / s['add_fe']) for s in m['scenes'])
    if any(x < 0 for x in m['ratios']):  # cheaper than dry: inside the timing noise, and below 1/10 all the same
        text += ('; a negative ratio means auto ran faster than the dry run, which is timing noise (see the dry '
                 'repeat above): what auto adds is then below what the machine resolves')
    return 'auto adds <= 1/10 of FlowEngine\'s added cost (the long shear runs)', m['met'], text


def distance_to_finest(runs):
    """The distances of auto and of FlowEngine default to FlowEngine finest, and the noise floor; None if either
    run did not sample."""
    auto, fe = find(runs, AUTO), find(runs, FLOWENGINE_DEFAULT)
    if not has_rows(auto, fe):
        return None
    da, df = auto['dist_flowengine']['d'], fe['dist_flowengine']['d']
    return {'auto': da, 'fe': df, 'noise': noise_floor(runs),
            'met': da <= df if math.isfinite(da) and math.isfinite(df) else None}


def distance_text(state, m):
    da, df, nf = m['auto'], m['fe'], m['noise']
    txt = ('d(msflow auto, FE finest) = %s, d(FE default, FE finest) = %s (ratio %s)'
           % (f(da), f(df), f(da / df if df else math.nan, '%.2f')))
    if nf:
        if max(da, df) < 2 * nf:
            verdict = 'both distances are below 2x the noise floor, so the comparison does not separate them'
        else:
            verdict = 'the difference is %s the noise floor' % ('above' if abs(da - df) > nf else 'within')
        txt += '; noise floor d = %s: %s' % (f(nf), verdict)
    return '%s: auto no farther from FlowEngine finest than FlowEngine default' % state, m['met'], txt


def auto_map_text(cells):
    """Whether auto ever diverged silently on the stability map; a clear stop with an error is allowed."""
    bad = [c for c in cells if c['status'] not in ('stable', 'error')]
    lost = [c for c in cells if lost_lateral(c)]
    txt = ('%d of %d auto cells stable, %d stopped with an error'
           % (sum(c['status'] == 'stable' for c in cells), len(cells), sum(c['status'] == 'error' for c in cells))
           + ''.join('; %s at Ew x%g, substepping=%s (%s/%s): %s; fluid / contact stiffness of a side wall %s'
                     % (c['status'], c['modulus'], c['substepping'], c.get('chosen_mode'), c.get('chosen_every'),
                        c.get('message', ''), stiffness_ratio_text(c)) for c in bad)
           + ''.join('; stable but the total lateral stress was lost by %.0f %% at Ew x%g, substepping=%s'
                     % (100 * c['lateral_error'], c['modulus'], c['substepping']) for c in lost))
    return 'no NaN or silent divergence at msflow auto on the stability map', not bad, txt


def duration_text(data):
    """Whether the mode ran within its time; a reduced full run is judged by its estimate for the full mode,
    undecided within 20 % of the limit."""
    tot = data['timings'].get('total_s', math.nan)
    lim = TIME_LIMITS['full'] if data['mode'] == 'full' else TIME_LIMITS['quick']
    if reduced(data):
        est = full_estimate_s(data, tot)
        return ('full mode under %d min' % (lim // 60), est < lim if est < 0.8 * lim or est > 1.2 * lim else None,
                'not run as such: this reduced run took %.1f min (%s); scaled to %.0f %% strain, about %.0f min on '
                'the machine as loaded' % (tot / 60, data['command'], 100 * FULL_STRAIN, est / 60))
    return ('%s mode under %d min' % (data['mode'], lim // 60), tot < lim,
            'this run took %.1f min (%s)' % (tot / 60, data['command']))
