"""doc/cyclic.md from the results of ``scripts/cyclic_resistance.py`` (one folder per state)::

    /usr/bin/python3 scripts/cyclic_report.py results/resistance_loose results/resistance_medium [--out doc/cyclic.md]
        [--findings doc/notes/cyclic-findings.md] [--figures cyclic] [--title TITLE]

Copies each state's resistance curve and, from its first mode's run at the largest CSR and first seed, the
effective stress path, the loops and r_u against the cycles into ``doc/figures/cyclic/`` (their names begin with
``--figures``, so that a page of other campaigns keeps its own); every number in the document is read from the
folders' resistance.json and the runs' summaries, except the hand-written ``--findings`` it includes.
"""
import argparse
import csv
import json
import os
import shutil
import sys

import numpy as np

import cyclic_resistance
from msflow import provenance, resistance

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
B_RANGE = (0.1, 0.5)          #: the issue's range for b (laboratory and DEM sands: 0.2-0.35)
FAST, SLOW = 20, 100          #: the largest CSR liquefies within FAST cycles; the smallest survives SLOW
TERZAGHI = 0.10               #: Terzaghi's residual on the walls, over sigma3, through the cycles
ORDER = ('loose', 'medium', 'dense')
CORES = 2                     #: this machine's: a campaign's runs at --jobs 2


def load(folder):
    with open(os.path.join(folder, 'resistance.json')) as f:
        r = json.load(f)
    r['folder'] = folder
    return r


def fmt(x, spec='%.2f', none='-'):
    return none if x is None else spec % x


def summary_of(r, mode, csr, seed):
    return summary_of_dir(os.path.join(r['folder'], 'runs', '%s_csr%g_seed%d' % (mode, csr, seed)))


def picked(r, mode):
    """'auto' and what the engine ran in at the end of each of its runs ('auto, lumped in 15 of 15 runs'), else
    *mode* itself."""
    if mode != 'auto':
        return mode
    ends = [s.get('engine_mode') for c in r['levels'] for seed in r['seeds'] for s in [summary_of(r, mode, c, seed)] if s]
    counts = sorted({m: ends.count(m) for m in ends}.items())
    return 'auto, ' + ', '.join('%s in %d of %d runs' % (m, n, len(ends)) for m, n in counts) if ends else mode


def run_history(r, row):
    """(summary, history rows, phase of each row in cycles, first liquefaction cycle or None) of a run (*row*: its
    mode, csr, seed and, with ``study``, its own frequency), or None when it left no history."""
    run = os.path.join(r['folder'], 'runs', '%s_csr%g_seed%d%s' % (
        row['mode'], row['csr'], row['seed'], '_f%g' % row['frequency'] if row.get('study') else ''))
    s = summary_of_dir(run)
    path = os.path.join(run, 'history.csv')
    if s is None or not os.path.exists(path):
        return None
    with open(path) as f:
        h = list(csv.DictReader(f))
    t = np.array([float(x['time']) for x in h])
    met = [v for v in (s['N_L_ru'], s['N_L_double_amplitude']) if v is not None]
    return s, h, (t - t[0]) * s['frequency'], (min(met) if met else None)


def achieved(r, row):
    """The run's achieved deviator over q_cyc, on the cycles before it liquefied (msflow.resistance), read again
    from its history (the campaigns' cycles.csv were written before the harmonic was fitted with a drift)."""
    got = run_history(r, row)
    if got is None:
        return None
    s, h, phase, first = got
    cycles = resistance.cycle_amplitudes(phase, [float(x['deviator_stress']) for x in h],
                                         resistance.SHAPE_HARMONIC[s.get('shape', 'sine')])
    a = resistance.achieved_amplitude(cycles, first)
    return a / s['q_cyc'] if a is not None else None


def residuals(r, row):
    """(largest |Terzaghi residual| over the whole run, over the rows before N_L, and their 95th percentile) of a
    run, from its history (rows before the first liquefaction criterion; all rows if it survived)."""
    got = run_history(r, row)
    if got is None:
        return None
    _, h, phase, first = got
    res = np.abs([float(x['terzaghi_residual']) for x in h])
    before = res[phase < (first if first is not None else np.inf)]
    before = before if before.size else res[:1]
    return float(res.max()), float(before.max()), float(np.percentile(before, 95))


def process_time(r, mode=None):
    """Seconds of the campaign's runs (their preparation and cycles, as each run timed them): (the curve's, the
    frequency study's), the latter the runs whose folders cyclic_resistance names with their frequency; with
    ``mode``, that mode's runs only (folders ``<mode>_csr...``)."""
    runs = os.path.join(r['folder'], 'runs')
    curve = rate = 0.0
    for name in os.listdir(runs):
        if mode is not None and not name.startswith(mode + '_csr'):
            continue
        s = summary_of_dir(os.path.join(runs, name))
        if s is not None:
            t = (s.get('wall_time_preparation_s') or 0.0) + (s.get('wall_time_shear_s') or 0.0)
            if '_f' in name.rsplit('_seed', 1)[-1]:
                rate += t
            else:
                curve += t
    return curve, rate


def engine_of(r):
    """The campaign's fluid beyond the paper's: its --permeability, --fluid-modulus and --engine attributes, or "the
    paper's"."""
    extra = dict(r.get('engine_extra') or {})
    for key, name in (('permeability', 'permeability'), ('fluid_modulus', 'fluidModulus')):
        if r.get(key) is not None:
            extra[name] = r[key]
    return ', '.join('%s=%s' % kv for kv in sorted(extra.items())) or "the paper's"


def summary_of_dir(run):
    path = os.path.join(run, 'summary.json')
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def settled_e0(r, mode):
    out = []
    for row in r['rows']:
        if row['mode'] != mode:
            continue
        s = summary_of(r, mode, row['csr'], row['seed'])
        if s and s.get('resettled'):
            out.append(s['resettled']['e0_cell'])
    return out


def copy_figures(r, figdir, prefix):
    state, mode, top, seed = r['state'], r['modes'][0], max(r['levels']), r['seeds'][0]
    run = os.path.join(r['folder'], 'runs', '%s_csr%g_seed%d' % (mode, top, seed))
    names = {}
    for src, tag in (('resistance.png', None), ('butterfly.png', 'butterfly'), ('loops.png', 'loops'),
                     ('cycles.png', 'cycles')):
        path = os.path.join(r['folder'], src) if tag is None else os.path.join(run, src)
        if os.path.exists(path):
            name = '%s_%s_%s' % (prefix, state, tag or 'resistance') + '.png'
            shutil.copyfile(path, os.path.join(figdir, name))
            names[tag or 'resistance'] = name
    return names, (mode, top, seed)


def levels_table(r, mode):
    lines = ['| CSR | N_L (r_u 0.95) per seed | mean | N_L (DA 5 %) per seed | q achieved / q_cyc, before N_L | '
             'abs. Terzaghi residual: max / max before N_L / 95th percentile before N_L | wall time per run [s] |',
             '|---|---|---|---|---|---|---|']
    for csr in r['levels']:
        rows = sorted((x for x in r['rows'] if x['mode'] == mode and x['csr'] == csr), key=lambda x: x['seed'])
        if not rows:
            continue

        def n(x, key):
            if x.get('cycles_run') is None:
                return x['status']
            return '%.2f' % x[key] if x[key] is not None else '> %.0f' % x['cycles_run']
        ru = [x['N_L_ru'] for x in rows]
        mean = '%.2f' % np.mean(ru) if all(v is not None for v in ru) else '-'
        q = [v for v in (achieved(r, x) for x in rows) if v is not None]
        t = [v for v in (residuals(r, x) for x in rows) if v is not None]
        w = [x['wall_time_shear_s'] for x in rows if x.get('wall_time_shear_s') is not None]
        lines.append('| %g | %s | %s | %s | %s | %s | %s |' % (
            csr, ', '.join(n(x, 'N_L_ru') for x in rows), mean, ', '.join(n(x, 'N_L_double_amplitude') for x in rows),
            '%.2f .. %.2f' % (min(q), max(q)) if q else '-',
            '%.3f / %.3f / %.3f' % tuple(max(v[k] for v in t) for k in range(3)) if t else '-',
            '%.0f' % np.mean(w) if w else '-'))
    return '\n'.join(lines)


def achieved_rows(r):
    """The campaign's rows with the CSR the platen achieved before liquefaction (``csr``) in place of the
    nominal one (kept as ``nominal_csr``); rows without a measured amplitude are left out."""
    out = []
    for x in r['rows']:
        ratio = achieved(r, x) if x.get('cycles_run') is not None else None
        if ratio is not None:
            out.append(dict(x, csr=x['csr'] * ratio, nominal_csr=x['csr'], ratio=ratio))
    return out


def achieved_fits(r):
    """Per mode: the fit of N_L (r_u) on the achieved CSR, as :func:`cyclic_resistance.analyse` gives it."""
    rows = achieved_rows(r)
    out = {}
    for mode in r['modes']:
        liq = [(x['csr'], x['N_L_ru']) for x in rows if x['mode'] == mode and x['N_L_ru'] is not None and x['N_L_ru'] > 0]
        f = resistance.fit([c for c, _ in liq], [n for _, n in liq]) if len(liq) >= 3 else None
        out[mode] = {'ru': {'fit': f, 'csr_15': resistance.csr_at(f, 15)}}
    return rows, out


def fit_line(f):
    if not f or f.get('b') is None:
        return 'no fit (fewer than three liquefied runs on two levels, or N_L not falling with the CSR)'
    return ('CSR = %.3g N_L^-%.3f (b standard error %.3f, log10 a standard error %.3f; %d runs; scatter of log10 N_L '
            'about the line %.2f)' % (f['a'], f['b'], f['b_se'], f['log10_a_se'], f['points'], f['scatter']))


def targets(r):
    """(target, measured, verdict) for one state, on its first mode (the fluid)."""
    mode = r['modes'][0]
    fits = r['fits'][mode]['ru']
    table = fits['levels']
    top, bottom = table[-1], table[0]
    out = []
    top_ok = top['liquefied'] == top['runs'] and top['N_L'] and max(top['N_L']) <= FAST
    out.append(('liquefies at the largest CSR (%g) within %d cycles' % (top['csr'], FAST),
                '%d of %d runs liquefied; N_L %s' % (top['liquefied'], top['runs'],
                                                     ', '.join('%.2f' % v for v in top['N_L']) or '-'),
                'met' if top_ok else 'missed'))
    bottom_ok = bottom['liquefied'] == 0 and (bottom['survived_to'] or 0) >= SLOW - 1e-6
    out.append(('survives %d cycles at the smallest CSR (%g)' % (SLOW, bottom['csr']),
                '%d of %d runs liquefied%s' % (bottom['liquefied'], bottom['runs'],
                                              '; N_L %s' % ', '.join('%.2f' % v for v in bottom['N_L'])
                                              if bottom['N_L'] else ''),
                'met' if bottom_ok else 'missed'))
    mono = fits['monotonic']
    out.append(('N_L falls monotonically with the CSR (mean of the seeds)', str(mono),
                'met' if mono else 'missed'))
    f = fits['fit']
    b = f.get('b') if f else None
    out.append(('fitted b in %g-%g' % B_RANGE, fmt(b, '%.3f') + (' +- %.3f' % f['b_se'] if b is not None else ''),
                'met' if b is not None and B_RANGE[0] <= b <= B_RANGE[1] else 'missed'))
    res = [v for v in (residuals(r, x) for x in r['rows'] if x['mode'] == mode) if v is not None]
    over = sum(1 for v in res if v[1] > TERZAGHI)
    out.append(('Terzaghi residual within %.0f %% of sigma3 through the cycles (to N_L)' % (100 * TERZAGHI),
                'largest %.3f before N_L (%d of %d runs over %.2f; 95th percentiles up to %.3f); %.3f with the cycle '
                'after N_L' % (max(v[1] for v in res), over, len(res), TERZAGHI, max(v[2] for v in res),
                               max(v[0] for v in res)) if res else '-',
                'met' if res and over == 0 else 'missed'))
    # One curve is one mode's levels x seeds: the other modes are comparisons run on the same specimens. The
    # first mode's runs include the specimens' preparation.
    seconds, rate = process_time(r, mode)
    hours = seconds / 3600.0 / CORES
    others = ['%s %.2f h' % (m, process_time(r, m)[0] / 3600.0 / CORES) for m in r['modes'][1:]]
    out.append(('the resistance curve of the state runs in under an hour on this machine (%s)' % mode,
                '%.2f h: %.0f s of runs (preparation and cycles) over %d cores; the frequency study %.0f s more%s'
                % (hours, seconds, CORES, rate, '; the other modes\' curves: ' + ', '.join(others) if others else ''),
                'met' if hours < 1 else 'missed'))
    return out


def denser_check(results):
    """At equal CSR the denser state takes more cycles: on the levels two states share, and on the fitted
    CSR at 15 cycles, in the looser campaign's first mode that the denser one ran too."""
    lines = []
    states = [r for s in ORDER for r in results if r['state'] == s]
    for a, b in zip(states, states[1:]):
        mode = next((m for m in a['modes'] if m in b['modes']), None)
        if mode is None:
            lines.append('| %s vs %s | no mode in both campaigns | - |' % (a['state'], b['state']))
            continue
        la = {lv['csr']: lv for lv in a['fits'][mode]['ru']['levels']}
        lb = {lv['csr']: lv for lv in b['fits'][mode]['ru']['levels']}
        shared = sorted(set(la) & set(lb))
        for c in shared:
            # the looser one's mean N_L over its liquefied runs, against the denser one's (None: none liquefied)
            ma = np.mean(la[c]['N_L']) if la[c]['N_L'] else None
            mb = np.mean(lb[c]['N_L']) if lb[c]['N_L'] else None
            verdict = ('met' if (ma is not None and (mb is None or mb > ma)) else 'missed')
            lines.append('| %s vs %s at CSR %g (%s) | %s vs %s | %s |' % (
                a['state'], b['state'], c, mode, _cycles(ma, la[c]), _cycles(mb, lb[c]), verdict))
        ca, cb = a['fits'][mode]['ru']['csr_15'], b['fits'][mode]['ru']['csr_15']
        lines.append('| %s vs %s: CSR at 15 cycles (fit, %s) | %s vs %s | %s |' % (
            a['state'], b['state'], mode, fmt(ca, '%.3g'), fmt(cb, '%.3g'),
            'met' if ca is not None and cb is not None and cb > ca else 'missed' if ca and cb else 'no fit'))
    return lines


def _cycles(mean, level):
    if level['liquefied'] == level['runs']:
        return 'N_L %.2f' % mean
    return '%d of %d liquefied%s' % (level['liquefied'], level['runs'],
                                    ', others > %.0f' % level['survived_to'] if level['survived_to'] else '')


def fluid_vs_cv(r):
    modes = r['modes']
    if len(modes) < 2:
        return []
    lines = ['| CSR | %s |' % ' | '.join('%s: mean N_L (liquefied/runs)' % m for m in modes),
             '|---|%s' % ('---|' * len(modes))]
    per = {m: {lv['csr']: lv for lv in r['fits'][m]['ru']['levels']} for m in modes}
    for c in r['levels']:
        cells = []
        for m in modes:
            lv = per[m].get(c)
            cells.append('-' if lv is None else '%s (%d/%d)' % (fmt(np.mean(lv['N_L']) if lv['N_L'] else None),
                                                                lv['liquefied'], lv['runs']))
        lines.append('| %g | %s |' % (c, ' | '.join(cells)))
    return lines


def frequency_runs(r):
    """{(mode, csr, seed): [summary, ...]}: every run of the campaign's folder at a frequency of its own
    (``<mode>_csr<CSR>_seed<k>_f<f>``, the --frequencies study and any run added so), with the campaign's run of
    the same mode, CSR and seed."""
    import re
    groups = {}
    runs = os.path.join(r['folder'], 'runs')
    for name in sorted(os.listdir(runs)):
        m = re.match(r'(.+)_csr([0-9.eE+-]+)_seed(\d+)_f([0-9.eE+-]+)$', name)
        s = summary_of_dir(os.path.join(runs, name)) if m else None
        if s is None:
            continue
        key = (m.group(1), float(m.group(2)), int(m.group(3)))
        groups.setdefault(key, []).append(dict(s, dir=name))
    for (mode, csr, seed), rows in groups.items():
        base = summary_of(r, mode, csr, seed)
        if base is not None:
            rows.append(dict(base, dir='%s_csr%g_seed%d' % (mode, csr, seed)))
        rows.sort(key=lambda s: s['frequency'])
    return groups


def frequency_table(r):
    groups = frequency_runs(r)
    if not groups:
        return []
    lines = ['| mode, CSR, seed | frequency [Hz] | N_L (r_u) | time to N_L [s] | N_L (DA 5 %) | median inertia number | '
             'q achieved / q_cyc |', '|---|---|---|---|---|---|---|']
    for (mode, csr, seed), rows in sorted(groups.items()):
        for s in rows:
            ratio = achieved(r, {'mode': mode, 'csr': csr, 'seed': seed, 'frequency': s['frequency'],
                                 'study': s['dir'].endswith('_f%g' % s['frequency'])})
            n = s['N_L_ru']
            lines.append('| %s, %g, %d | %g | %s | %s | %s | %s | %s |' % (
                mode, csr, seed, s['frequency'], fmt(n) if n is not None else '> %.0f' % s['cycles_run'],
                fmt(n / s['frequency'] if n is not None else None), fmt(s['N_L_double_amplitude']),
                fmt(s['inertia_number_median'], '%.2g'), fmt(ratio)))
    return lines


def section(r, figdir, prefix):
    names, (mode, top, seed) = copy_figures(r, figdir, prefix)
    e0 = settled_e0(r, r['modes'][0])
    first = summary_of(r, mode, top, seed) or {}
    out = ['## %s' % r['state'], '',
           '*Campaign: %s*' % r['header'].strip().strip('*'), '',
           '%d CSR levels x %d seeds x modes %s; %s balls; void ratio of the cell after settling %s; frequency '
           '%s Hz; fluid engine %s; runs stop %g cycles after the first criterion or at %g cycles; %.0f min of '
           'runs in all (timed with %d runs at a time).' % (
               len(r['levels']), len(r['seeds']), ', '.join(r['modes']), first.get('n_balls', '-'),
               '%.3f (%.3f .. %.3f)' % (np.mean(e0), min(e0), max(e0)) if e0 else '-',
               fmt(first.get('frequency'), '%g'), engine_of(r), r['stop_after'], r['max_cycles'],
               sum(process_time(r)) / 60.0, r.get('jobs', CORES)), '']
    rows, afits = achieved_fits(r)
    name = '%s_%s_resistance_achieved.png' % (prefix, r['state'])
    cyclic_resistance.figure(os.path.join(figdir, name), r['state'] + ' (achieved CSR)', rows, afits,
                             r['max_cycles'], ylabel='CSR achieved before liquefaction')
    names['achieved'] = name
    for m in r['modes']:
        f = r['fits'][m]
        out += ['### %s' % picked(r, m), '', levels_table(r, m), '',
                '- fit on r_u, nominal CSR: %s' % fit_line(f['ru']['fit']),
                '- fit on r_u, achieved CSR: %s; CSR at 15 cycles %s' % (
                    fit_line(afits[m]['ru']['fit']), fmt(afits[m]['ru']['csr_15'], '%.3g')),
                '- CSR at 15 cycles (fit): %s; N_L monotonic in the CSR: %s' % (fmt(f['ru']['csr_15'], '%.3g'),
                                                                            f['ru']['monotonic']),
                '- fit on DA 5 %%: %s' % fit_line(f['double_amplitude']['fit']), '']
    cmp = fluid_vs_cv(r)
    if cmp:
        out += ['### The modes side by side', ''] + cmp + ['']
    ft = frequency_table(r)
    if ft:
        out += ['### Loading rate', ''] + ft + ['']
    out += ['### Targets (%s)' % r['modes'][0], '', '| target | measured | verdict |', '|---|---|---|']
    out += ['| %s | %s | %s |' % t for t in targets(r)]
    out += ['']
    if 'resistance' in names:
        out += ['![%s resistance](figures/cyclic/%s) ![%s resistance, achieved](figures/cyclic/%s)' % (
            r['state'], names['resistance'], r['state'], names['achieved']), '']
    figs = [(k, names[k]) for k in ('butterfly', 'loops', 'cycles') if k in names]
    if figs:
        out += ['%s, CSR %g, seed %d:' % (mode, top, seed), '']
        out += ['![%s %s](figures/cyclic/%s)' % (r['state'], k, n) for k, n in figs] + ['']
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('folders', nargs='+')
    ap.add_argument('--out', default=os.path.join(REPO, 'doc', 'cyclic.md'))
    ap.add_argument('--findings', default=os.path.join(REPO, 'doc', 'notes', 'cyclic-findings.md'),
                    help='the hand-written section on what the campaigns say, included as it is')
    ap.add_argument('--figures', default='cyclic', help='the beginning of the figures\' names (default cyclic)')
    ap.add_argument('--title', default='Cyclic undrained triaxial tests: the liquefaction resistance curve')
    args = ap.parse_args(argv)
    results = sorted((load(f) for f in args.folders), key=lambda r: ORDER.index(r['state']))
    figdir = os.path.join(os.path.dirname(os.path.abspath(args.out)), 'figures', 'cyclic')
    os.makedirs(figdir, exist_ok=True)
    doc = ['# ' + args.title, '',
           provenance.header(REPO, ['/usr/bin/python3', 'scripts/cyclic_report.py'] +
                             list(sys.argv[1:] if argv is None else argv)).strip(), '',
           open(os.path.join(REPO, 'doc', 'notes', 'cyclic-method.md')).read().strip(), '',
           open(args.findings).read().strip(), '']
    for r in results:
        doc += section(r, figdir, args.figures)
    dense = denser_check(results)
    if dense:
        doc += ['## Denser takes more cycles', '', '| comparison | cycles | verdict |', '|---|---|---|'] + dense + ['']
    with open(args.out, 'w') as f:
        f.write('\n'.join(doc).rstrip() + '\n')
    print('wrote %s' % args.out)


if __name__ == '__main__':
    main()
