"""The report's figures, each written under the figure directory; every function returns the paths it wrote."""
import math
import os

import numpy as np

from . import facts
from .analysis import BC_LOST, lost_lateral, noise_floor
from .lookup import DRY, find, is_dry_repeat, is_noise

STATUS_COLOURS = {'stable': '#4daf4a', 'diverged': '#e41a1c', 'error': '#ff7f00', 'crashed': '#000000',
                  'timeout': '#984ea3', 'missing': '#bbbbbb'}
BC_LOST_COLOUR = '#d9ef8b'


def _plt():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def _save(fig, figdir, name):
    """Lay out, write figdir/name at the report's resolution, close; return the path."""
    fig.tight_layout()
    path = os.path.join(figdir, name)
    fig.savefig(path, dpi=110)
    _plt().close(fig)
    return path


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


def curves(data, figdir):
    """u, p' against axial strain and q against p', one figure per scene."""
    plt = _plt()
    paths = []
    for state, runs in data['shear'].items():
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
        ax[0].set(xlabel='axial strain [%]', ylabel='pore pressure u [kPa] (cv: %s - sigma\'_3)'
                  % facts.kpa(facts.confining(data)))
        ax[1].set(xlabel='axial strain [%]', ylabel="mean effective stress p' [kPa] (Love-Weber)")
        ax[2].set(xlabel="p' [kPa]", ylabel='deviator q [kPa] (walls)')
        ax[0].legend(fontsize=7, loc='lower left')
        fig.suptitle('%s box specimen, undrained shear at %g m/s' % (state, facts.velocity(data)))
        paths.append(_save(fig, figdir, 'curves_%s.png' % state))
    return paths


def speed_accuracy(data, figdir):
    """Distance to each reference against cost and wall time, every shear run but the controls."""
    plt = _plt()
    fig, ax = plt.subplots(2, 2, figsize=(13, 10))
    first = list(data['shear'])[0] if data['shear'] else None
    for state, runs in data['shear'].items():
        _speed_points(ax, state, runs, state == first)
        _speed_floors(ax, state, runs)
    for j, ref in enumerate(('msflow coupled every 1 (finest)', 'FlowEngine finest')):
        for i, xl in enumerate(('cost [ns per ball-step]', 'wall time of the shear run [s]')):
            a = ax[i, j]
            a.set(xscale='log', yscale='log', xlabel=xl,
                  ylabel="distance d of (u, p') / %s to %s" % (facts.kpa(facts.confining(data)), ref))
            a.grid(True, which='both', alpha=0.3)
    ax[0, 0].legend(fontsize=7, title='o loose, ^ dense; dotted: dry cost', title_fontsize=7)
    fig.suptitle('Speed against accuracy (d floored at 1e-3 on the log scale: a reference against itself)')
    return _save(fig, figdir, 'speed_accuracy.png')


def _speed_points(ax, state, runs, labelled):
    marker = {'loose': 'o', 'dense': '^'}.get(state, 'o')
    for r in runs:
        if not r.get('rows') or is_noise(r) or is_dry_repeat(r):
            continue
        st = _style(r['method'])
        for j, ref in enumerate(('msflow', 'flowengine')):
            d = r['dist_' + ref]['d']
            for i, key in enumerate(('ns_per_ball_step', 'wall_s')):
                x = r.get(key)
                if x is None or not math.isfinite(d):
                    continue
                ax[i, j].scatter(x, max(d, 1e-3), color=st['color'], marker=marker, s=55, edgecolor='k',
                                 linewidth=0.5, label=r['label'] if labelled else None, zorder=3)


def _speed_floors(ax, state, runs):
    """The noise floor of the distances and the dry run's cost and time, as lines."""
    nf = noise_floor(runs)
    if nf:
        for a in ax.ravel():
            a.axhline(nf, color='0.3', ls='--' if state == 'loose' else '-.', lw=0.8, label='noise floor (%s)' % state)
    dry = find(runs, DRY)
    if dry and dry.get('ns_per_ball_step'):
        for j in range(2):
            ax[0, j].axvline(dry['ns_per_ball_step'], color='0.6', ls=':')
            ax[1, j].axvline(dry['wall_s'], color='0.6', ls=':')


def _cell_face(c):
    """Colour and text of a map cell."""
    s = c['status']
    colour, txt = STATUS_COLOURS.get(s, '#bbbbbb'), s
    if lost_lateral(c):
        colour, txt = BC_LOST_COLOUR, 'stable,\nBC lost (%.0f %%)' % (100 * c['lateral_error'])
    if c.get('chosen_mode'):
        txt += '\n%s/%s' % (c['chosen_mode'], c.get('chosen_every'))
    return colour, txt


def _grid(ax, cells, rows, cols, rowkey, colkey, title):
    from matplotlib.patches import Patch
    plt = _plt()
    for i, rv in enumerate(rows):
        for j, cv in enumerate(cols):
            c = [x for x in cells if rowkey(x) == rv and colkey(x) == cv]
            if not c:
                continue
            colour, txt = _cell_face(c[0])
            ax.add_patch(plt.Rectangle((j, i), 1, 1, color=colour))
            ax.text(j + 0.5, i + 0.5, txt, ha='center', va='center', fontsize=7,
                    color='w' if c[0]['status'] in ('crashed', 'diverged') else 'k')
    ax.set_xlim(0, len(cols))
    ax.set_ylim(0, len(rows))
    ax.set_xticks(np.arange(len(cols)) + 0.5)
    ax.set_yticks(np.arange(len(rows)) + 0.5)
    ax.set_title(title, fontsize=9)
    handles = [Patch(color=v, label=k) for k, v in STATUS_COLOURS.items() if k != 'missing']
    handles.insert(1, Patch(color=BC_LOST_COLOUR, label='stable, lateral\nstress lost > %.0f %%' % (100 * BC_LOST)))
    ax.legend(handles=handles, fontsize=6, loc='upper left', bbox_to_anchor=(1.0, 1.0))


def _in_order(cells, key):
    """The distinct keys of *cells*, in the order they first appear."""
    out = []
    for c in cells:
        if key(c) not in out:
            out.append(key(c))
    return out


def maps(data, figdir):
    """The stability maps of msflow and of FlowEngine (with the dry control), for those that were run."""
    paths = []
    if data['map_msflow']:
        paths.append(_map_msflow(data['map_msflow'], figdir))
    if data['map_flowengine']:
        paths.append(_map_flowengine(data['map_flowengine'], figdir))
    return paths


def _map_msflow(cells, figdir):
    plt = _plt()
    subs = sorted(set(c['substepping'] for c in cells), reverse=True)

    def row_of(c):
        return c['label'].replace(', substepping=%s' % c['substepping'], '').replace('msflow ', '')
    rows = _in_order(cells, row_of)
    mods = sorted(set(c['modulus'] for c in cells))
    fig, axes = plt.subplots(1, len(subs), figsize=(6.5 * len(subs), 0.6 * len(rows) + 2.2), squeeze=False)
    for ax, sub in zip(axes[0], subs):
        sel = [c for c in cells if c['substepping'] == sub]
        _grid(ax, sel, rows, mods, row_of, lambda x: x['modulus'], 'msflow, substepping=%s' % sub)
        ax.set_xticklabels(['Ew x%g' % m for m in mods])
        ax.set_yticklabels(rows, fontsize=7)
    return _save(fig, figdir, 'stability_msflow.png')


def _map_flowengine(cells, figdir):
    plt = _plt()
    dts = sorted(set(c['dt'] for c in cells))
    mods = sorted(set(c['modulus'] for c in cells if c['method']['kind'] == 'flowengine'))
    fig, ax = plt.subplots(figsize=(8.5, 0.45 * (2 * len(dts) + 1) + 2.5))

    def row_of(x):
        if x['method']['kind'] == 'dry':
            return 'dry dt x%g' % x['dt']
        extra = ', '.join('%s=%s' % kv for kv in sorted(x['method'].items()) if kv[0] not in ('kind', 'preset'))
        return 'FlowEngine%s dt x%g' % ((' ' + extra) if extra else '', x['dt'])

    def column_of(x):
        return '-' if x['method']['kind'] == 'dry' else x['modulus']
    rows = _in_order(sorted(cells, key=lambda x: (x['method']['kind'] != 'dry', len(x['method']), x['dt'])), row_of)
    _grid(ax, cells, rows, ['-'] + mods, row_of, column_of, 'FlowEngine (default settings) and the dry control')
    ax.set_xticklabels(['dry'] + ['K_f x%g' % m for m in mods])
    ax.set_yticklabels(rows, fontsize=7)
    return _save(fig, figdir, 'stability_flowengine.png')


def scaling(data, figdir):
    """Cost per ball-step against the number of balls, one line per method."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 5))
    series = {}
    for s in data['scaling']:
        for r in s['runs']:
            if r.get('ns_per_ball_step'):
                series.setdefault(r['label'], (r['method'], []))[1].append((s['balls'], r['ns_per_ball_step']))
    for lab, (method, pts) in series.items():
        pts.sort()
        st = _style(method)
        ax.plot([p[0] for p in pts], [p[1] for p in pts], color=st['color'], ls=st['ls'], marker=st['marker'],
                label=lab + (' (floor)' if method['kind'] == 'dry' else ''))
    th = facts.threads(data['scaling'])
    ax.set(xscale='log', yscale='log', xlabel='balls N', ylabel='cost [ns per ball-step]',
           title='Scaling on the dry benchmark box%s' % (' (%s thread%s)' % (' or '.join(str(t) for t in th),
                                                                            '' if th == [1] else 's') if th else ''))
    ax.grid(True, which='both', alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, figdir, 'scaling.png')
