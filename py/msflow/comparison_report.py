"""The report of ``scripts/compare_flowengine.py``: figures, CSV files and ``comparison.md``, all made from the
measured results dict the script assembles (nothing here is a number typed in by hand).

:func:`write` is the entry point.  Distances are :func:`msflow.comparison_metrics.distance`.
"""
import csv
import math
import os
import time

import numpy as np

from . import comparison_metrics as metrics
from .comparison_methods import EW_PAPER, FLOWENGINE_PRESETS, K_PAPER, RHO_W, G, label

CONFINING = 20e3
FIGDIR = os.path.join('figures', 'comparison')
#: How the verdict names a map cell's status.
STATUS_WORDS = {'error': 'stops with a clear error'}
STATUS_COLOURS = {'stable': '#4daf4a', 'diverged': '#e41a1c', 'error': '#ff7f00', 'crashed': '#000000',
                  'timeout': '#984ea3', 'missing': '#bbbbbb'}


def _plt():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def _f(x, fmt='%.3g'):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return 'n/a'
    return fmt % x


def _find(runs, method):
    for r in runs:
        if r.get('method') == method:
            return r
    return None


def _dry_cost(runs):
    dry = _find(runs, {'kind': 'dry'})
    return dry.get('ns_per_ball_step') if dry else None


# --- analysis ------------------------------------------------------------------------------------
def analyse(results, msflow_ref, fe_ref):
    """Add distances to both references and the cost ratio to dry to every shear run, in place."""
    for state, runs in results['shear'].items():
        refs = {'msflow': _find(runs, msflow_ref), 'flowengine': _find(runs, fe_ref)}
        dry = _dry_cost(runs)
        for r in runs:
            for name, ref in refs.items():
                ok = ref is not None and ref.get('rows') and r.get('rows')
                r['dist_' + name] = metrics.distance(r, ref, CONFINING) if ok else \
                    {'d_u': math.nan, 'd_p': math.nan, 'd': math.nan, 'upto': 0.0}
            c = r.get('ns_per_ball_step')
            r['x_dry'] = c / dry if (c and dry) else math.nan


# --- figures -------------------------------------------------------------------------------------
def _style(method):
    k = method['kind']
    if k == 'dry':
        return dict(color='0.5', ls=':', marker='x')
    if k == 'cv':
        return dict(color='k', ls='--', marker='+')
    if k == 'flowengine':
        return dict(color={'finest': '#08306b', 'default': '#2171b5', 'coarse': '#6baed6'}.get(
            method.get('preset', 'default'), '#2171b5'), ls='-', marker='s')
    if method.get('mode', 'auto') == 'auto':
        return dict(color='#c51b8a', ls='-', marker='*')
    shades = {0: '#fdae6b', 1: '#7f2704', 5: '#a63603', 20: '#d94801', 50: '#f16913'}
    st = dict(color=shades.get(method.get('every'), '#fd8d3c'), ls='-', marker='o')
    if method.get('cellVolumeConstraint') is False:
        st.update(ls='-.', marker='D')
    return st


def _clip_to_fluid_runs(ax, runs):
    """Axis limits from the runs other than constant volume, whose stresses may be far larger; say so."""
    other = [r for r in runs if r.get('rows') and r['method']['kind'] != 'cv']
    cv = [r for r in runs if r.get('rows') and r['method']['kind'] == 'cv']
    if not other or not cv:
        return
    for k, (key, axis) in enumerate((('u', 'y'), ('p_eff', 'y'), ('p_eff', 'x'))):
        v = np.array([row[key] for r in other for row in r['rows']]) / 1e3
        lo, hi = float(v.min()), float(v.max())
        pad = 0.1 * (hi - lo + 1.0)
        cvv = np.array([row[key] for row in cv[0]['rows']]) / 1e3
        if cvv.min() < lo - pad or cvv.max() > hi + pad:
            (ax[k].set_ylim if axis == 'y' else ax[k].set_xlim)(lo - pad, hi + pad)
            ax[k].text(0.02, 0.95, 'constant volume leaves the axes (%s %.0f kPa at the end)'
                       % ('u' if key == 'u' else "p'", cvv[-1]), transform=ax[k].transAxes, fontsize=7)
    q = np.array([row['q'] for r in other for row in r['rows']]) / 1e3
    ax[2].set_ylim(min(0.0, float(q.min())), 1.1 * float(q.max()) + 1.0)


def fig_curves(results, figdir):
    plt = _plt()
    paths = []
    for state, runs in results['shear'].items():
        fig, ax = plt.subplots(1, 3, figsize=(15, 4.5))
        for r in runs:
            if not r.get('rows'):
                continue
            st = _style(r['method'])
            e = 100 * np.array([row['axial_strain'] for row in r['rows']])
            kw = dict(color=st['color'], ls=st['ls'], lw=1.2, label=r['label'])
            ax[0].plot(e, np.array([row['u'] for row in r['rows']]) / 1e3, **kw)
            ax[1].plot(e, np.array([row['p_eff'] for row in r['rows']]) / 1e3, **kw)
            ax[2].plot(np.array([row['p_eff'] for row in r['rows']]) / 1e3,
                       np.array([row['q'] for row in r['rows']]) / 1e3, **kw)
        _clip_to_fluid_runs(ax, runs)
        ax[0].set(xlabel='axial strain [%]', ylabel='pore pressure u [kPa] (cv: 20 kPa - sigma\'_3)')
        ax[1].set(xlabel='axial strain [%]', ylabel="mean effective stress p' [kPa] (Love-Weber)")
        ax[2].set(xlabel="p' [kPa]", ylabel='deviator q [kPa] (walls)')
        ax[0].legend(fontsize=7, loc='lower left')
        fig.suptitle('%s box specimen, undrained shear at 0.01 m/s' % state)
        p = _save(fig, figdir, 'curves_%s.png' % state)
        paths.append(p)
    return paths


def _noise_floor(runs):
    a = _find(runs, {'kind': 'msflow'})
    nz = [r for r in runs if 'noise floor' in r.get('label', '')]
    if a and nz and a.get('rows') and nz[0].get('rows'):
        return metrics.distance(nz[0], a, CONFINING)['d']
    return None


def fig_speed_accuracy(results, figdir):
    plt = _plt()
    fig, ax = plt.subplots(2, 2, figsize=(13, 10))
    markers = {'loose': 'o', 'dense': '^'}
    first = list(results['shear'])[0] if results['shear'] else None
    for state, runs in results['shear'].items():
        for r in runs:
            if not r.get('rows') or 'noise floor' in r.get('label', '') or r.get('label') == 'dry drained (repeat)':
                continue
            st = _style(r['method'])
            for j, ref in enumerate(('msflow', 'flowengine')):
                d = r['dist_' + ref]['d']
                for i, key in enumerate(('ns_per_ball_step', 'wall_s')):
                    x = r.get(key)
                    if x is None or not math.isfinite(d):
                        continue
                    ax[i, j].scatter(x, max(d, 1e-3), color=st['color'], marker=markers.get(state, 'o'), s=55,
                                     edgecolor='k', linewidth=0.5, label=r['label'] if state == first else None,
                                     zorder=3)
        nf = _noise_floor(runs)
        if nf:
            for a in ax.ravel():
                a.axhline(nf, color='0.3', ls='--' if state == 'loose' else '-.', lw=0.8,
                          label='noise floor (%s)' % state)
        dry = _find(runs, {'kind': 'dry'})
        if dry and dry.get('ns_per_ball_step'):
            for j in range(2):
                ax[0, j].axvline(dry['ns_per_ball_step'], color='0.6', ls=':')
                ax[1, j].axvline(dry['wall_s'], color='0.6', ls=':')
    for j, ref in enumerate(('msflow coupled every 1 (finest)', 'FlowEngine finest')):
        for i, xl in enumerate(('cost [ns per ball-step]', 'wall time of the shear run [s]')):
            a = ax[i, j]
            a.set(xscale='log', yscale='log', xlabel=xl, ylabel="distance d of (u, p') / 20 kPa to %s" % ref)
            a.grid(True, which='both', alpha=0.3)
    ax[0, 0].legend(fontsize=7, title='o loose, ^ dense; dotted: dry cost', title_fontsize=7)
    fig.suptitle('Speed against accuracy (d floored at 1e-3 on the log scale: a reference against itself)')
    p = _save(fig, figdir, 'speed_accuracy.png')
    return p


BC_LOST = 0.10  # a stable run whose total lateral stress left 20 kPa by more than this is marked 'BC lost'


def _save(fig, figdir, name):
    """Lay out, write figdir/name at the report's resolution, close; return the path."""
    fig.tight_layout()
    path = os.path.join(figdir, name)
    fig.savefig(path, dpi=110)
    _plt().close(fig)
    return path


def _grid(ax, cells, rows, cols, rowkey, colkey, title):
    from matplotlib.patches import Patch
    plt = _plt()
    for i, rv in enumerate(rows):
        for j, cv in enumerate(cols):
            c = [x for x in cells if rowkey(x) == rv and colkey(x) == cv]
            if not c:
                continue
            c = c[0]
            s = c['status']
            colour = STATUS_COLOURS.get(s, '#bbbbbb')
            txt = s
            lost = s == 'stable' and (c.get('lateral_error') or 0) > BC_LOST
            if lost:
                colour, txt = '#d9ef8b', 'stable,\nBC lost (%.0f %%)' % (100 * c['lateral_error'])
            if c.get('chosen_mode'):
                txt += '\n%s/%s' % (c['chosen_mode'], c.get('chosen_every'))
            ax.add_patch(plt.Rectangle((j, i), 1, 1, color=colour))
            ax.text(j + 0.5, i + 0.5, txt, ha='center', va='center', fontsize=7,
                    color='w' if s in ('crashed', 'diverged') else 'k')
    ax.set_xlim(0, len(cols))
    ax.set_ylim(0, len(rows))
    ax.set_xticks(np.arange(len(cols)) + 0.5)
    ax.set_yticks(np.arange(len(rows)) + 0.5)
    ax.set_title(title, fontsize=9)
    handles = [Patch(color=v, label=k) for k, v in STATUS_COLOURS.items() if k != 'missing']
    handles.insert(1, Patch(color='#d9ef8b', label='stable, lateral\nstress lost > %.0f %%' % (100 * BC_LOST)))
    ax.legend(handles=handles, fontsize=6, loc='upper left', bbox_to_anchor=(1.0, 1.0))


def fig_maps(results, figdir):
    plt = _plt()
    paths = []
    cells = results['map_msflow']
    subs = sorted(set(c['substepping'] for c in cells), reverse=True)
    def row_of(c):
        return c['label'].replace(', substepping=%s' % c['substepping'], '').replace('msflow ', '')
    rows = []
    for c in cells:
        if row_of(c) not in rows:
            rows.append(row_of(c))
    mods = sorted(set(c['modulus'] for c in cells))
    if cells:
        fig, axes = plt.subplots(1, len(subs), figsize=(6.5 * len(subs), 0.6 * len(rows) + 2.2), squeeze=False)
        for ax, sub in zip(axes[0], subs):
            sel = [c for c in cells if c['substepping'] == sub]
            _grid(ax, sel, rows, mods, row_of, lambda x: x['modulus'], 'msflow, substepping=%s' % sub)
            ax.set_xticklabels(['Ew x%g' % m for m in mods])
            ax.set_yticklabels(rows, fontsize=7)
        p = _save(fig, figdir, 'stability_msflow.png')
        paths.append(p)
    cells = results['map_flowengine']
    if cells:
        dts = sorted(set(c['dt'] for c in cells))
        mods = sorted(set(c['modulus'] for c in cells if c['method']['kind'] == 'flowengine'))
        fig, ax = plt.subplots(figsize=(8.5, 0.45 * (2 * len(dts) + 1) + 2.5))
        def rk(x):
            if x['method']['kind'] == 'dry':
                return 'dry dt x%g' % x['dt']
            extra = ', '.join('%s=%s' % kv for kv in sorted(x['method'].items()) if kv[0] not in ('kind', 'preset'))
            return 'FlowEngine%s dt x%g' % ((' ' + extra) if extra else '', x['dt'])

        def ck(x):
            return '-' if x['method']['kind'] == 'dry' else x['modulus']
        rowsf = []
        for c in sorted(cells, key=lambda x: (x['method']['kind'] != 'dry', len(x['method']), x['dt'])):
            if rk(c) not in rowsf:
                rowsf.append(rk(c))
        cols = ['-'] + mods
        _grid(ax, cells, rowsf, cols, rk, ck, 'FlowEngine (default settings) and the dry control')
        ax.set_xticklabels(['dry'] + ['K_f x%g' % m for m in mods])
        ax.set_yticklabels(rowsf, fontsize=7)
        p = _save(fig, figdir, 'stability_flowengine.png')
        paths.append(p)
    return paths


def fig_scaling(results, figdir):
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 5))
    series = {}
    for s in results['scaling']:
        for r in s['runs']:
            if r.get('ns_per_ball_step'):
                series.setdefault(r['label'], (r['method'], []))[1].append((s['balls'], r['ns_per_ball_step']))
    for lab, (method, pts) in series.items():
        pts.sort()
        st = _style(method)
        ax.plot([p[0] for p in pts], [p[1] for p in pts], color=st['color'], ls=st['ls'], marker=st['marker'],
                label=lab + (' (floor)' if method['kind'] == 'dry' else ''))
    ax.set(xscale='log', yscale='log', xlabel='balls N', ylabel='cost [ns per ball-step]',
           title='Scaling on the dry benchmark box (1 thread)')
    ax.grid(True, which='both', alpha=0.3)
    ax.legend(fontsize=8)
    p = _save(fig, figdir, 'scaling.png')
    return p


# --- CSV ----------------------------------------------------------------------------------------
def write_csv(results, figdir):
    paths = []
    p = os.path.join(figdir, 'shear_runs.csv')
    with open(p, 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(['scene', 'method', 'status', 'message', 'steps', 'wall_s', 'ns_per_ball_step', 'x_dry',
                    'final_axial_strain', 'final_u_Pa', 'final_p_eff_Pa', 'final_q_Pa', 'chosen_mode', 'chosen_every',
                    'd_u_msflow_ref', 'd_p_msflow_ref', 'd_msflow_ref', 'd_u_flowengine_ref', 'd_p_flowengine_ref',
                    'd_flowengine_ref'])
        for state, runs in results['shear'].items():
            for r in runs:
                last = r['rows'][-1] if r.get('rows') else {}
                w.writerow([state, r['label'], r['status'], r.get('message', ''), r.get('steps'), r.get('wall_s'),
                            r.get('ns_per_ball_step'), r.get('x_dry'), last.get('axial_strain'), last.get('u'),
                            last.get('p_eff'), last.get('q'), r.get('chosen_mode'), r.get('chosen_every')]
                           + [r['dist_' + ref][k] for ref in ('msflow', 'flowengine') for k in ('d_u', 'd_p', 'd')])
    paths.append(p)
    p = os.path.join(figdir, 'shear_curves.csv')
    with open(p, 'w', newline='') as f:
        w = csv.writer(f)
        keys = ['axial_strain', 'volumetric_strain', 'u', 'p_eff', 'q', 'sigma_axial', 'sigma_lateral', 'speed', 'iter']
        w.writerow(['scene', 'method'] + keys)
        for state, runs in results['shear'].items():
            for r in runs:
                for row in r.get('rows') or []:
                    w.writerow([state, r['label']] + [row[k] for k in keys])
    paths.append(p)
    p = os.path.join(figdir, 'stability.csv')
    with open(p, 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(['map', 'method', 'substepping', 'modulus_multiplier', 'dt_multiplier', 'status', 'chosen_mode',
                    'chosen_every', 'steps', 'max_abs_u_Pa', 'lateral_error', 'ns_per_ball_step', 'message'])
        for name in ('map_msflow', 'map_flowengine'):
            for c in results[name]:
                w.writerow([name[4:], c['label'], c.get('substepping', ''), c['modulus'], c['dt'], c['status'],
                            c.get('chosen_mode'), c.get('chosen_every'), c.get('steps'), c.get('max_abs_u'),
                            c.get('lateral_error'), c.get('ns_per_ball_step'), c.get('message', '')])
    paths.append(p)
    p = os.path.join(figdir, 'scaling.csv')
    with open(p, 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(['balls', 'method', 'status', 'ns_per_ball_step', 'x_dry', 'chosen_mode', 'chosen_every',
                    'gather_s', 'core_s', 'scatter_s', 'wall_s'])
        for s in results['scaling']:
            dry = _find(s['runs'], {'kind': 'dry'})
            dc = dry.get('ns_per_ball_step') if dry else None
            for r in s['runs']:
                t = r.get('timers') or {}
                c = r.get('ns_per_ball_step')
                w.writerow([s['balls'], r['label'], r.get('status'), c, c / dc if (c and dc) else '',
                            r.get('chosen_mode'), r.get('chosen_every'), t.get('gather'), t.get('core'),
                            t.get('scatter'), r.get('wall_s')])
    paths.append(p)
    return paths


# --- markdown ----------------------------------------------------------------------------------
def _table(header, rows):
    out = ['| ' + ' | '.join(header) + ' |', '|' + '---|' * len(header)]
    out += ['| ' + ' | '.join(str(c) for c in row) + ' |' for row in rows]
    return '\n'.join(out)


def _reduced(results):
    return results['mode'] == 'full' and any(o in results.get('command', '') for o in
                                             ('--strain', '--scenes', '--map-steps', '--scaling'))


def _scaling_at(results, n):
    best = None
    for s in results['scaling']:
        if best is None or abs(math.log(s['balls'] / n)) < abs(math.log(best['balls'] / n)):
            best = s
    return best


def targets(results, msflow_ref, fe_ref):
    """The issue's targets, measured: list of (name, met (True/False/None), text)."""
    out = []
    s = _scaling_at(results, 2000) if results['scaling'] else None
    if s is not None:
        runs = s['runs']
        dry, auto, fe = (_find(runs, m) for m in ({'kind': 'dry'}, {'kind': 'msflow'}, {'kind': 'flowengine',
                                                                                       'preset': 'default'}))
        if dry and auto and fe and all(r.get('ns_per_ball_step') for r in (dry, auto, fe)):
            d = dry['ns_per_ball_step']
            add_auto, add_fe = auto['ns_per_ball_step'] / d - 1.0, fe['ns_per_ball_step'] / d - 1.0
            met = add_auto <= 0.1 * add_fe if add_auto >= 0 else None
            txt = ('on the %d-ball box, msflow auto (%s, every %s) costs %.3f x dry (adds %+.1f %%), FlowEngine default '
                   '%.2f x dry (adds %+.0f %%): msflow adds %.3g of what FlowEngine adds (target <= 0.1)'
                   % (s['balls'], auto.get('chosen_mode'), auto.get('chosen_every'), auto['ns_per_ball_step'] / d,
                      100 * add_auto, fe['ns_per_ball_step'] / d, 100 * add_fe,
                      add_auto / add_fe if add_fe > 0 else math.nan))
            if met is None:
                txt += ('; auto measured cheaper than dry: on this loaded machine the timing noise of these short runs '
                        'exceeds the cost auto adds, so this measurement does not decide the target')
            elif not met:
                txt += '; missed by a factor %.2f' % (add_auto / (0.1 * add_fe)) + _where_time(auto, s)
            eng = fe.get('engines_ns') or {}
            if eng.get('flow'):
                txt += '; FlowEngine itself took %.0f %% of its run (YADE engine timing)' % (
                    100.0 * eng['flow'] / max(sum(eng.values()), 1))
            out.append(('auto adds <= 1/10 of FlowEngine\'s added cost (2,000 balls)', met, txt))
        else:
            out.append(('auto adds <= 1/10 of FlowEngine\'s added cost (2,000 balls)', None,
                        'not measured: a run is missing at %d balls' % s['balls']))
    long_runs = []
    for state, runs in results['shear'].items():
        dry, auto, fe = _find(runs, {'kind': 'dry'}), _find(runs, {'kind': 'msflow'}), _find(runs, flowengine_default())
        if dry and auto and fe and all(r.get('x_dry') and math.isfinite(r['x_dry']) for r in (auto, fe)):
            long_runs.append('%s (%d balls, %s steps): auto adds %+.0f %%, FlowEngine default %+.0f %%, ratio %.3g'
                             % (state, auto.get('balls', 0), auto.get('steps'), 100 * (auto['x_dry'] - 1),
                                100 * (fe['x_dry'] - 1), (auto['x_dry'] - 1) / (fe['x_dry'] - 1)))
    if long_runs:
        ratios = [(r['x_dry'] - 1) / (f['x_dry'] - 1) for runs in results['shear'].values()
                  for r, f in [(_find(runs, {'kind': 'msflow'}), _find(runs, flowengine_default()))] if r and f and
                  r.get('x_dry') and f.get('x_dry')]
        text = '; '.join(long_runs)
        if any(x < 0 for x in ratios):  # cheaper than dry: inside the timing noise, and below 1/10 all the same
            text += ('; a negative ratio means auto ran faster than the dry run, which is timing noise (see the dry '
                     'repeat above): what auto adds is then below what the machine resolves')
        out.append(('auto adds <= 1/10 of FlowEngine\'s added cost (the long shear runs)',
                    all(x <= 0.1 for x in ratios) if ratios else None, text))
    for state, runs in results['shear'].items():
        auto, fe = _find(runs, {'kind': 'msflow'}), _find(runs, flowengine_default())
        if auto and fe and auto.get('rows') and fe.get('rows'):
            da, df = auto['dist_flowengine']['d'], fe['dist_flowengine']['d']
            met = da <= df if math.isfinite(da) and math.isfinite(df) else None
            txt = ('d(msflow auto, FE finest) = %s, d(FE default, FE finest) = %s (ratio %s)'
                   % (_f(da), _f(df), _f(da / df if df else math.nan, '%.2f')))
            nf = _noise_floor(runs)
            if nf:
                txt += ('; noise floor d = %s: %s' % (_f(nf), 'both distances are below 2x the noise floor, so the '
                                                       'comparison does not separate them' if max(da, df) < 2 * nf else
                                                       'the difference is %s the noise floor' %
                                                       ('above' if abs(da - df) > nf else 'within')))
            out.append(('%s: auto no farther from FlowEngine finest than FlowEngine default' % state, met, txt))
    cells = [c for c in results['map_msflow'] if c['method'].get('mode', 'auto') == 'auto']
    bad = [c for c in cells if c['status'] not in ('stable', 'error')]  # a clear stop is allowed, not silent
    lost = [c for c in cells if c['status'] == 'stable' and (c.get('lateral_error') or 0) > BC_LOST]
    if cells:
        out.append(('no NaN or silent divergence at msflow auto on the stability map', not bad,
                    '%d of %d auto cells stable, %d stopped with an error%s'
                    % (sum(c['status'] == 'stable' for c in cells), len(cells),
                       sum(c['status'] == 'error' for c in cells),
                                                      ''.join('; %s at Ew x%g, substepping=%s (%s/%s): %s; fluid / '
                                                              'contact stiffness of a side wall %s'
                                                              % (c['status'], c['modulus'], c['substepping'],
                                                                 c.get('chosen_mode'), c.get('chosen_every'),
                                                                 c.get('message', ''), _ratio(c)) for c in bad))
                    + ''.join('; stable but the total lateral stress was lost by %.0f %% at Ew x%g, substepping=%s'
                              % (100 * c['lateral_error'], c['modulus'], c['substepping']) for c in lost)))
    tot = results['timings'].get('total_s', math.nan)
    lim = 3600 if results['mode'] == 'full' else 300
    if _reduced(results):
        sh = results['timings'].get('shear_s', 0)
        est = tot + sh * (0.10 / results['config']['strain'] - 1.0)
        out.append(('full mode under 60 min', est < lim if est < 0.8 * lim or est > 1.2 * lim else None,
                    'not run as such: this reduced run took %.1f min (%s); scaled to 10 %% strain, about %.0f min on '
                    'the machine as loaded' % (tot / 60, results['command'], est / 60)))
    else:
        out.append(('%s mode under %d min' % (results['mode'], lim // 60), tot < lim,
                    'this run took %.1f min (%s)' % (tot / 60, results['command'])))
    return out


def flowengine_default():
    return {'kind': 'flowengine', 'preset': 'default'}


def _where_time(run, s):
    t = run.get('timers') or {}
    steps = s.get('steps') or 1
    n = s['balls']
    parts = ['%s %.0f ns/ball-step' % (k, 1e9 * t[k] / steps / n) for k in ('gather', 'core', 'scatter') if k in t]
    eng = run.get('engines_ns') or {}
    yade = sum(v for k, v in eng.items() if k != 'fluid')
    if eng:
        parts.append('YADE engines %.0f ns/ball-step' % (yade / steps / n))
    return ' (where the time goes: ' + ', '.join(parts) + ')' if parts else ''


def write(results, out, msflow_ref, fe_ref):
    """Make the figures and CSVs under ``<out>/figures/comparison`` and write ``<out>/comparison.md``."""
    figdir = os.path.join(out, FIGDIR)
    os.makedirs(figdir, exist_ok=True)
    analyse(results, msflow_ref, fe_ref)
    figs = {'curves': fig_curves(results, figdir), 'speed': fig_speed_accuracy(results, figdir),
            'maps': fig_maps(results, figdir), 'scaling': fig_scaling(results, figdir)}
    csvs = write_csv(results, figdir)
    md = markdown(results, msflow_ref, fe_ref, figs, csvs, out)
    path = os.path.join(out, 'comparison.md')
    with open(path, 'w') as f:
        f.write(md)
    return path


def _rel(p, out):
    return os.path.relpath(p, out)


FRICTION_ALL_WALLS = 0.6


def markdown(results, msflow_ref, fe_ref, figs, csvs, out):
    L = []
    cfg = results['config']
    tm = results['timings']
    L.append('# msflow against FlowEngine and the constant-volume method\n')
    L.append('*Generated by `scripts/compare_flowengine.py` on commit %s, %s; do not edit by hand.*\n'
             % ((results.get('code_state') or {}).get('commit') or 'unknown',
                time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime(results.get('finished', time.time())))))
    L.append('Command: `OMP_NUM_THREADS=1 %s` (%s mode). It took %.1f min: specimens %.0f s, shear runs %.0f s, '
             'stability maps %.0f s, scaling %.0f s. The machine has 2 cores; each run is one single-threaded YADE '
             'process; the shear runs and the maps ran %d at a time, the scaling runs alone (their costs are the '
             'scaling figure).\n'
             % (results['command'], results['mode'], tm.get('total_s', 0) / 60, tm.get('specimens_s', 0),
                tm.get('shear_s', 0), tm.get('maps_s', 0), tm.get('scaling_s', 0), cfg.get('jobs', 1)))
    la = results.get('load_average')
    if la and la.get('end'):
        L.append('Load average of the machine (1, 5, 15 min) at the start: %s; at the end: %s.\n'
                 % (', '.join('%.1f' % x for x in la['start']), ', '.join('%.1f' % x for x in la['end'])))
    cs = results.get('code_state')
    if cs:
        L.append('Code: commit %s%s; msflow imported from `%s`.\n'
                 % (cs.get('commit') or '?', (' with uncommitted changes to %s' % ', '.join('`%s`' % m for m in
                                                                                       cs['modified']))
                    if cs.get('modified') else '', cs.get('msflow_from', '?'))
                 + (cs['note'] + '\n' if cs.get('note') else ''))
    if results['mode'] == 'quick':
        L.append('**This is a `--quick` run**: its numbers are smoke-test numbers, not the comparison.\n')
    elif _reduced(results):
        sh = tm.get('shear_s', 0)
        est = tm.get('total_s', 0) + sh * (0.10 / cfg['strain'] - 1.0)
        L.append('**This is a reduced version of the full mode** (`%s`): the full mode shears to 10 %% axial strain; '
                 'this run sheared to %.0f %%, because the machine was shared with other engineers\' simulations '
                 '(see the timing noise below) and the full mode would not have finished by the deadline. Scaling '
                 'the shear time by the strain, the full mode would have taken about %.0f min on the machine as loaded '
                 'during this run.\n' % (results['command'], 100 * cfg['strain'], est / 60))

    L.append('## Set-up\n')
    spec_rows = [[s, d['n_balls'], _f(d['e0_cell'], '%.3f'), _f(d['e0_inner'], '%.3f'), d['converged'],
                  _f(d['prepare_s'], '%.0f')] for s, d in results['specimens'].items()]
    L.append(_table(['specimen (box, seed %d)' % cfg['seed'], 'balls', 'e0 (cell)', 'e0 (inner)', 'at rest',
                     'prepared in [s]'], spec_rows) + '\n')
    L.append('Every specimen is `msflow.specimen.prepare(\'box\', state, seed)`: six box walls driven by a '
             '`TriaxialStressController`, 20 kPa, friction 0.6, damping 0.7. Each shear starts from the saved '
             'specimen, moves the top wall down at 0.01 m/s to %.0f %% axial strain and samples %d times. Effective '
             'stress p\' is the Love-Weber contact stress (`msflow.stress.love_weber`), u the method\'s mean pore '
             'pressure, q the wall deviator. The side walls hold a *total* lateral stress of 20 kPa in every fluid '
             'run.\n' % (100 * cfg['strain'], cfg['points']))
    mu = cfg.get('lateral_friction', FRICTION_ALL_WALLS)
    if mu == FRICTION_ALL_WALLS:
        L.append('The friction 0.6 is on every wall, the side walls included (the paper\'s value for all walls). The '
                 'triaxial scripts default to frictionless lateral walls instead (doc/validation.md): with friction, '
                 'rigid side walls carry axial load as a silo does. The methods are still compared on identical '
                 'scenes.\n')
    else:
        L.append('During shear the four side walls have friction %g (`msflow.specimen.set_lateral_friction`, as '
                 'the triaxial scripts default to: a membrane carries no axial load, while rigid side walls with '
                 'the paper\'s 0.6 carry it as a silo does, see doc/validation.md); the platens keep 0.6. '
                 'Preparation is unchanged.\n' % mu)
    L.append('* **dry drained**: no fluid; u = 0.')
    L.append('* **constant volume** (the incompressible limit, no fluid): the side walls move so that the cell '
             'volume stays constant; the equivalent pore pressure is u = 20 kPa - sigma\'_3 (the lateral wall stress).')
    L.append('* **msflow**: `MeasurementSphereFlowEngine`, Ew = 2.0x10^6.5 Pa, k = %g m/s, the paper\'s law '
             'du = -Ew deps_v; `auto` and `mode=\'coupled\'` at several `every`. Its wall forces are permanent '
             'forces, seen by the controller.' % K_PAPER)
    L.append('* **FlowEngine** (YADE 2023.02a DEM-PFV), undrained: `bndCondIsPressure=[0]*6` (all six boundaries '
             'no-flux), `boundaryUseMaxMin=[0]*6` (the fluid domain follows the walls, `wallThickness` = the walls\'), '
             '`permeabilityFactor = -k/(rho_w g)` = %.3g (a negative value is read as Darcy k/mu), `fluidBulkModulus` '
             'K_f = Ew x n0. Presets: %s. FlowEngine adds its wall forces with `addF`, which the next '
             '`ForceResetter` clears, so it is inserted *before* the `TriaxialStressController`, which then sees them '
             'and holds the total lateral stress (after it, the controller held the effective stress at 20 kPa and '
             'the total fell to 16.2 kPa at 0.1 %% strain).'
             % (-K_PAPER / (RHO_W * G), '; '.join('%s %s' % (k, ', '.join('%s=%s' % kv for kv in v.items()))
                                                  for k, v in FLOWENGINE_PRESETS.items())))
    L.append('* **Matched pressure laws.** FlowEngine\'s compressible fluid follows du = -(K_f/n) deps_v (its pore '
             'volume is n V); the paper\'s law is du = -Ew deps_v. FlowEngine is given K_f = Ew n0, n0 the porosity '
             'of the whole cell at the start of shear (%s), so both give u = -Ew eps_v for a closed cell.\n'
             % ', '.join('%s %.3f' % (s, runs[0].get('porosity0', math.nan)) for s, runs in results['shear'].items()
                         if runs and runs[0].get('porosity0')))

    L.append('## Stress paths\n')
    for state, runs in results['shear'].items():
        dry = _find(runs, {'kind': 'dry'})
        if dry and dry.get('rows'):
            last = dry['rows'][-1]
            ev = last['volumetric_strain']
            L.append('* %s: in the dry drained test the specimen %s by %.2f %% of its volume at %.1f %% axial strain, so '
                     'undrained its pore pressure goes %s.' % (state, 'dilates' if ev < 0 else 'contracts', 100 * abs(ev),
                                                              100 * last['axial_strain'],
                                                              'negative (suction)' if ev < 0 else 'positive'))
    L.append('')
    for p in figs['curves']:
        L.append('![](%s)\n' % _rel(p, out))

    L.append('## Speed against accuracy\n')
    L.append('Distance of a run to a reference (`msflow.comparison_metrics`): d_u and d_p\' are the RMS over the '
             'axial-strain range of (u - u_ref)/20 kPa and (p\' - p\'_ref)/20 kPa, d = sqrt((d_u^2 + d_p\'^2)/2). '
             'References: msflow coupled every 1 (`%s`) and FlowEngine finest (`%s`). Cost is the time inside '
             '`O.run` per ball and DEM step; x dry is the cost over the dry run\'s on the same specimen.\n'
             % (label(msflow_ref), label(fe_ref)))
    for state, runs in results['shear'].items():
        L.append('### %s\n' % state)
        rows = []
        for r in runs:
            last = r['rows'][-1] if r.get('rows') else {}
            dm, dfe = r['dist_msflow'], r['dist_flowengine']
            mode = ('%s, every %s' % (r.get('chosen_mode'), r.get('chosen_every'))) if r.get('chosen_mode') else ''
            rows.append([r['label'], r['status'] + (' (%s)' % r['message'] if r.get('message') else ''),
                         _f(r.get('wall_s'), '%.1f'), _f(r.get('ns_per_ball_step'), '%.0f'), _f(r.get('x_dry'), '%.2f'),
                         mode, _lat(r), _f(100 * last.get('axial_strain', math.nan), '%.1f'),
                         _f(last.get('u', math.nan) / 1e3, '%.1f'), _f(last.get('p_eff', math.nan) / 1e3, '%.1f'),
                         '%s / %s / %s' % (_f(dm['d_u']), _f(dm['d_p']), _f(dm['d'])),
                         '%s / %s / %s' % (_f(dfe['d_u']), _f(dfe['d_p']), _f(dfe['d']))])
        L.append(_table(['method', 'status', 'wall [s]', 'ns/ball-step', 'x dry', 'msflow chose', 'max lateral error [%]',
                         'final strain [%]',
                         'final u [kPa]', 'final p\' [kPa]', 'to msflow ref d_u / d_p\' / d',
                         'to FE ref d_u / d_p\' / d'], rows) + '\n')
        spikes = _lateral_spikes(runs)
        if spikes:
            L.append('Samples whose total lateral stress is more than 5 %% off 20 kPa (a sample every %.1f %% of '
                     'strain): %s.\n' % (100 * cfg['strain'] / cfg['points'], '; '.join(spikes)))
    L.append('![](%s)\n' % _rel(figs['speed'], out))
    L.append(_references_text(results))

    L.append('## Stability maps\n')
    L.append('Short runs of the %s specimen (%d DEM steps each, one YADE process each) at the fluid modulus times '
             '1 ... 1000 (msflow\'s Ew, FlowEngine\'s K_f). **stable**: finite and bounded; **diverged**: a sample '
             'was non-finite, a ball moved faster than 1 m/s, or |u| or p\' exceeded 50 x 20 kPa (the script\'s '
             'detector: a silent divergence); **error**: the engine stopped with an exception (msflow names the '
             'sphere with a non-finite pressure); **crashed**: the process died (segfault, abort); **timeout**. '
             'msflow rows without `every` use its automatic interval; the label under each status is the mode and '
             'interval msflow used.\n' % ('loose' if 'loose' in results['shear'] else list(results['shear'])[0],
                                           cfg['map_steps']))
    for p in figs['maps']:
        L.append('![](%s)\n' % _rel(p, out))
    rows = []
    for c in results['map_msflow']:
        rows.append(['msflow', c['label'].replace('msflow ', ''), c['substepping'], 'x%g' % c['modulus'], 'x%g' % c['dt'],
                     c['status'], '%s/%s' % (c.get('chosen_mode'), c.get('chosen_every')) if c.get('chosen_mode') else '',
                     _f(c.get('max_abs_u', math.nan) / 1e3, '%.3g'), _f(100 * (c.get('lateral_error') or math.nan), '%.3g'),
                     _ratio(c), _f(c.get('ns_per_ball_step'), '%.0f'), c.get('message', '')[:90]])
    for c in results['map_flowengine']:
        rows.append(['FlowEngine' if c['method']['kind'] == 'flowengine' else 'dry', c['label'], '',
                     'x%g' % c['modulus'] if c['method']['kind'] == 'flowengine' else '-', 'x%g' % c['dt'], c['status'],
                     '', _f(c.get('max_abs_u', math.nan) / 1e3, '%.3g'), _f(100 * (c.get('lateral_error') or math.nan), '%.3g'),
                     _ratio(c), _f(c.get('ns_per_ball_step'), '%.0f'), c.get('message', '')[:90]])
    L.append(_table(['map', 'method', 'substepping', 'modulus', 'dt', 'status', 'mode/every', 'max |u| [kPa]',
                     'max lateral error [%]', 'fluid / contact wall stiffness', 'ns/ball-step', 'message'], rows) + '\n')
    L.append('*max lateral error*: the largest |sigma_3 - 20 kPa| / 20 kPa of the total lateral wall stress over the '
             'samples: a run can stay finite and still lose its boundary condition (the controller cannot hold the '
             'total stress against a stiff fluid). *fluid / contact wall stiffness*: when the four side walls (area A '
             'each) move together, each feels the closed cell\'s fluid as a spring Ew A (4 A) / V (K_f / n in place of '
             'Ew for FlowEngine), while the `TriaxialStressController` that moves them estimates a wall\'s stiffness '
             'from its loaded contacts only (sum of kn, measured at the start of each run; YADE 2023.02a\'s controller '
             'has no fluid term). Its servo step then overshoots, and when the skeleton liquefies the contact '
             'stiffness collapses and the walls swing. msflow checks this ratio at its first update and stops with a '
             'RuntimeError above `servoLimit` (default 0.15, `msflow.servo_check`).\n')

    L.append('## Scaling\n')
    L.append('Dry benchmark boxes (`msflow.benchmark_scene.consolidatedBox`: a relaxed random packing of solid fraction '
             '0.58 loaded by the walls towards 20 kPa for at most %d steps, then sheared at 0.01 m/s with the side walls '
             'at 20 kPa; the contacts per ball are in the table); the cost is measured over the steps given after a '
             '200-step warm-up, with YADE\'s engine timing on for every method. These are cost measurements: msflow runs '
             'with its servo check off (`servoLimit=0`), because a box loaded for a bounded number of steps can stop '
             'with few loaded wall contacts, which the check counts against it, and a swinging servo then agitates '
             'the packing (see the collider and rebuild columns). Before this commit the boxes started as a cloud '
             'compacted for a bounded wall time; the 20,000-ball one stopped at 0.38 contacts per ball, a gas, not a '
             'packing, whose spheres the divergence guard now stops (doc/method.md, section 10).\n'
             % cfg['scaling_consolidate_steps'])
    L.append('![](%s)\n' % _rel(figs['scaling'], out))
    rows = []
    for s in results['scaling']:
        dry = _find(s['runs'], {'kind': 'dry'})
        dc = dry.get('ns_per_ball_step') if dry else None
        for r in s['runs']:
            c = r.get('ns_per_ball_step')
            t = r.get('timers') or {}
            sh = ''
            if t and s.get('steps'):
                sh = ', '.join('%s %.0f' % (k, 1e9 * t[k] / s['steps'] / s['balls']) for k in ('gather', 'core', 'scatter'))
            if (r.get('core_updates') or 0) > 0:  # rebuilds over the core's updates (a mode switch restarts its count)
                sh += '; rebuilds %d, local %d of %d updates' % (r['membership_rebuilds'], r.get('local_rebuilds', 0),
                                                                   r['core_updates'])
            eng = r.get('engines_ns') or {}
            per = (s.get('steps') or 1) * s['balls']
            rows.append([s['balls'], s.get('steps', ''), _f(s.get('mean_stress', math.nan) / 1e3, '%.1f'),
                         _f(s.get('contacts_per_ball', math.nan), '%.1f'), r['label'],
                         r.get('status', 'ok'), _f(c, '%.0f'), _f(c / dc if (c and dc) else math.nan, '%.2f'),
                         ('%s/%s' % (r.get('chosen_mode'), r.get('chosen_every'))) if r.get('chosen_mode') else '', sh,
                         _f(eng.get('InsertionSortCollider', math.nan) / per, '%.0f'),
                         _f(eng.get('flow', math.nan) / per, '%.0f')])
    L.append(_table(['balls', 'steps', 'p at start [kPa]', 'contacts per ball', 'method', 'status', 'ns/ball-step', 'x dry', 'mode/every',
                     'msflow gather, core, scatter [ns/ball-step]', 'collider [ns/ball-step]',
                     'FlowEngine [ns/ball-step]'], rows) + '\n')
    L.append('*p at start*: mean wall stress when the consolidation stopped (20 kPa is the target). The collider column is '
             'YADE\'s `InsertionSortCollider` time: it rises when balls move far enough to need a new sort, so a large '
             'value in a fluid run against the dry one means the fluid forces are agitating the packing; *rebuilds* '
             'counts the timed updates at which the core rebuilt all its neighbour lists, *local* those at which it '
             'searched again around the few balls that had moved half the skin (doc/method.md, section 1).\n')

    L.append('## Targets\n')
    rows = [[n, {True: 'met', False: '**missed**', None: 'undecided'}[m], t] for n, m, t in targets(results, msflow_ref, fe_ref)]
    L.append(_table(['target', 'result', 'measured'], rows) + '\n')

    L.append('## Verdict\n')
    L.append(_verdict(results) + '\n')
    L.append('## What msflow\'s auto picks, and why\n')
    L.append(_auto_text(results) + '\n')
    L.append('## Raw results\n')
    L.append('\n'.join('* `%s`' % _rel(p, out) for p in csvs) + '\n')
    return '\n'.join(L) + '\n'


def _ratio(c):
    w = c.get('wall_stiffness') or {}
    if not w.get('contacts') or not w.get('fluid'):
        return '-'
    return _f(w['fluid'] / w['contacts'], '%.3g')


def _lateral_spikes(runs, tolerance=0.05):
    """For each fluid run that lost the lateral stress at some sample: how many samples, and where."""
    out = []
    for r in runs:
        if r['method']['kind'] not in ('msflow', 'flowengine') or not r.get('rows'):
            continue
        off = [row for row in r['rows'][1:] if abs(row['sigma_lateral'] / CONFINING - 1.0) > tolerance]
        if off:
            out.append('%s: %d of %d (%s)' % (r['label'], len(off), len(r['rows']) - 1, ', '.join(
                '%.1f %% strain: %.1f kPa' % (100 * row['axial_strain'], row['sigma_lateral'] / 1e3) for row in off[:4])
                + (' ...' if len(off) > 4 else '')))
    return out


def _lat(r):
    if r['method']['kind'] == 'cv' or r.get('lateral_error') is None:
        return '-'
    return _f(100 * r['lateral_error'], '%.2g')


def _references_text(results):
    L = ['### The two references\n']
    for state, runs in results['shear'].items():
        m = _find(runs, {'kind': 'msflow', 'mode': 'coupled', 'every': 1})
        fe = _find(runs, {'kind': 'flowengine', 'preset': 'finest'})
        if m and fe and m.get('rows') and fe.get('rows'):
            d = m['dist_flowengine']
            L.append('* %s: the two references are d = %s apart (d_u %s, d_p\' %s).' % (state, _f(d['d']), _f(d['d_u']),
                                                                                        _f(d['d_p'])))
        a = _find(runs, {'kind': 'msflow'})
        nz = [r for r in runs if 'noise floor' in r.get('label', '')]
        if a and nz and a.get('rows') and nz[0].get('rows'):
            dn = metrics.distance(nz[0], a, CONFINING)
            L.append('  Noise floor: msflow auto with Ew changed by 0.1 %% is d = %s (d_u %s, d_p\' %s) from msflow auto. '
                     'The undrained DEM is chaotic (the skeleton\'s volume change sets u, u sets p\', and p\' the '
                     'skeleton\'s stiffness and its volume change: a suction makes a dilatant skeleton stiffer and '
                     'more dilatant, and a contractive one near zero p\' liquefies at a moment small differences '
                     'decide), so distances of this order separate runs that differ by nothing physical.' % (_f(dn['d']), _f(dn['d_u']), _f(dn['d_p'])))
        rep = [r for r in runs if r.get('label') == 'dry drained (repeat)']
        dry = _find(runs, {'kind': 'dry'})
        if rep and dry and rep[0].get('ns_per_ball_step') and dry.get('ns_per_ball_step'):
            L.append('  Timing noise: the dry run repeated at the end of the %s runs cost %.2f x the first one.'
                     % (state, rep[0]['ns_per_ball_step'] / dry['ns_per_ball_step']))
    L.append('\nBoth engines obey the matched law: the table below gives, for every fluid run, the RMS over the run of '
             '(u - Ew eps_v) / 20 kPa, eps_v the cell\'s volumetric strain from the walls (compression positive).\n')
    rows = []
    for state, runs in results['shear'].items():
        for r in runs:
            if r['method']['kind'] in ('msflow', 'flowengine') and r.get('rows'):
                ew = r['method'].get('fluidModulus', EW_PAPER)
                res = [(row['u'] - ew * row['volumetric_strain']) / CONFINING for row in r['rows']]
                rows.append([state, r['label'], _f(float(np.sqrt(np.mean(np.square(res)))), '%.2g')])
    if rows:
        L.append(_table(['scene', 'run', 'RMS (u - Ew eps_v) / 20 kPa'], rows) + '\n')
    L.append('So u differs between two runs only as far as the volume change of the skeleton differs, and that '
             'depends on how each engine pushes on the balls. The two references model the same fluid on different '
             'grids. FlowEngine\'s pores are the tetrahedra of the regular Delaunay triangulation of the balls: each '
             'pore\'s pressure follows the change of *its* void volume, fluid flows through throats whose conductance '
             'comes from the local geometry, and the force on a ball integrates the pore pressures over its surface; '
             'the network is rebuilt every `meshUpdateInterval` steps, with the pressures carried over. msflow\'s '
             'pores are overlapping measurement spheres of radius 2R: each pressure follows the least-squares strain of '
             'the ~11 balls cutting the sphere (a smoothed strain), the force on a ball is the seepage force of the '
             'fitted pressure gradient, and the cell-volume constraint makes the mean follow the walls\' volume. '
             'With drainage far faster than loading, both fields are nearly uniform; the local differences then '
             'change the balls\' paths, and in a dilatant undrained test any change of path is amplified (suction '
             'raises p\', which makes the skeleton stiffer and more dilatant). A distance between the references '
             'of the order of the noise floor means they agree as closely as two runs of either can; a distance of a '
             'method to either reference that is below the references\' distance to each other cannot rank it.\n')
    for state, runs in results['shear'].items():
        fd, ff = _find(runs, {'kind': 'flowengine', 'preset': 'default'}), _find(runs, {'kind': 'flowengine',
                                                                                      'preset': 'finest'})
        if fd and ff and fd.get('rows') and ff.get('rows'):
            L.append('* %s: FlowEngine default against FlowEngine finest (meshUpdateInterval %d against %d): d = %s.'
                     % (state, FLOWENGINE_PRESETS['default']['meshUpdateInterval'],
                        FLOWENGINE_PRESETS['finest']['meshUpdateInterval'], _f(fd['dist_flowengine']['d'])))
    L.append('')
    return '\n'.join(L)


def _verdict(results):
    def cost(method):
        vals = [r.get('x_dry') for runs in results['shear'].values() for r in runs if r.get('method') == method]
        vals = [v for v in vals if v and math.isfinite(v)]
        if not vals:
            return 'n/a'
        lo, hi = '%.2f' % min(vals), '%.2f' % max(vals)
        return lo if lo == hi else '%s-%s' % (lo, hi)

    def breaks(pred):
        bad = [c for c in results['map_msflow'] + results['map_flowengine'] if pred(c) and (c['status'] != 'stable' or
               (c.get('lateral_error') or 0) > BC_LOST)]
        bad = [dict(c, status='lateral stress lost (%.0f %%)' % (100 * c['lateral_error'])) if c['status'] == 'stable'
               else c for c in bad]
        if not bad:
            n = len([c for c in results['map_msflow'] + results['map_flowengine'] if pred(c)])
            return 'stable on all %d map cells' % n if n else 'not mapped'
        return '; '.join('%s%s at %sx%g%s' % (STATUS_WORDS.get(c['status'], c['status']), ' (%s)' % c['label'] if c['method'].get('multithread') else '',
                                              'dt x%g, modulus ' % c['dt'] if c['dt'] != 1 else 'modulus ',
                                            c['modulus'], '' if c.get('substepping', True) else ', no substepping')
                         for c in bad[:6]) + (' ...' if len(bad) > 6 else '')

    rows = [
        ['dry drained', 'no pore pressure (drained limit)', cost({'kind': 'dry'}), 'n/a',
         'drained tests; the cost floor'],
        ['constant volume', 'incompressible undrained limit only: u from the lateral walls, no fluid modulus, no '
         'flow', cost({'kind': 'cv'}), 'n/a', 'undrained tests with a stiff fluid; no partial drainage'],
        ['msflow auto', 'the mode the scene needs (lumped here: one pressure of the closed cell, u = -Ew eps_v)',
         cost({'kind': 'msflow'}), breaks(lambda c: c['method'].get('kind') == 'msflow' and c['method'].get('mode',
                                                                                                        'auto') == 'auto'),
         'closed cells whose drainage time is far below the loading time'],
        ['msflow coupled', 'per-sphere pressures and Darcy flow between measurement spheres (the paper\'s method)',
         ', '.join('every %d: %s' % (e, cost({'kind': 'msflow', 'mode': 'coupled', 'every': e})) for e in (1, 5, 20, 50)),
         breaks(lambda c: c['method'].get('kind') == 'msflow' and c['method'].get('mode') == 'coupled'),
         'partial drainage, drained boundaries, local pressure fields, liquefaction'],
        ['FlowEngine', 'pore-scale pressure per Delaunay pore, implicit flow, compressible fluid',
         ', '.join('%s: %s' % (p, cost({'kind': 'flowengine', 'preset': p})) for p in FLOWENGINE_PRESETS),
         breaks(lambda c: c['method'].get('kind') == 'flowengine'),
         'pore-scale flow, six axis-aligned walls (a box), spheres only'],
    ]
    return _table(['method', 'resolves', 'cost (x dry, shear runs)', 'where it breaks (stability map)',
                   'fits'], rows)


def _auto_text(results):
    L = []
    for state, runs in results['shear'].items():
        a = _find(runs, {'kind': 'msflow'})
        if a and a.get('chosen_mode'):
            L.append('* %s box: **%s**, every %s DEM steps (automatic interval: a fifth of the lag at which the fluid '
                     'spring on a ball would make the lagged update unstable, at most 50); the engine\'s reason: "%s".'
                     % (state, a['chosen_mode'], a.get('chosen_every'),
                        a.get('why') or 'drainage number %s' % _f(a.get('drainage_number'))))
    c = K_PAPER * EW_PAPER / (RHO_W * G)
    L.append('\nThe drainage number is (L^2/c) / (time for 1 %% axial strain), with c = k Ew/(rho_w g) = %.3g m2/s '
             '(L = 0.1 m: drainage time %.3g s, against 0.1 s for 1 %% strain at 0.01 m/s). Pressure evens out across '
             'the specimen far faster than the load changes it, so one lumped pressure of the closed cell is the model '
             'the scene needs; the table above shows what the finer models add (their distance to the lumped run) and '
             'what they cost.' % (c, 0.1 ** 2 / c))
    for state, runs in results['shear'].items():
        a, m = _find(runs, {'kind': 'msflow'}), _find(runs, {'kind': 'msflow', 'mode': 'coupled', 'every': 1})
        if a and m and a.get('rows') and m.get('rows'):
            L.append('* %s: lumped (auto) against coupled every 1: d = %s (d_u %s, d_p\' %s) at %s x the cost '
                     '(%.2f x dry against %.2f x dry).'
                     % (state, _f(a['dist_msflow']['d']), _f(a['dist_msflow']['d_u']), _f(a['dist_msflow']['d_p']),
                        _f(a['x_dry'] / m['x_dry'] if m.get('x_dry') else math.nan, '%.2f'), a['x_dry'], m['x_dry']))
            nf = _noise_floor(runs)
            if nf:
                L.append('  The noise floor (the same lumped run with Ew x1.001) is d = %s: the lumped model is %s.'
                         % (_f(nf), 'within it, i.e. the coupled method adds nothing measurable here'
                            if a['dist_msflow']['d'] <= nf else
                            '%.1f x farther than that from coupled every 1' % (a['dist_msflow']['d'] / nf)))
    return '\n'.join(L)
