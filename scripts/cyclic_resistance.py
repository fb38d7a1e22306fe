"""The liquefaction resistance curve of one state: cyclic undrained tests at several CSR x seeds, N_L per run,
the fit CSR = a N_L^-b (msflow.resistance) and the CSR-N_L figure::

    /usr/bin/python3 scripts/cyclic_resistance.py --state medium --csr 0.1,0.15,0.2,0.25 [--seeds 1,2,3]
        [--modes coupled,constant-volume] [--jobs 2] [--frequency 10] [--frequencies 5,20] [--max-cycles 100] [--stop-after 1]
        [--permeability K] [--fluid-modulus EW] [--engine NAME=VALUE] [--out results/resistance_medium] [--resume] [--quick]

Every run is ``yade -n -x scripts/cyclic_triaxial.py`` in a process of its own (``--jobs`` at a time), in
``OUT/runs/<mode>_csr<CSR>_seed<k>``. The first mode's runs at the largest CSR prepare each seed's specimen;
every other run, the other modes' too, loads it (``--specimen``), so the fluid and the constant-volume
shortcut see the same packings. N_L is the cycle at which r_u first reaches 0.95 (msflow.cyclic); the
double-amplitude criterion is recorded beside it and fitted apart. A run stops ``--stop-after`` cycles after
its first criterion, or at ``--max-cycles`` ("survived"). ``--resume`` keeps the runs that have a summary.

Writes OUT/resistance.csv (one row per run), OUT/resistance.json (levels, fits, the run's provenance and wall
time) and OUT/resistance.png; ``scripts/cyclic_report.py`` makes doc/cyclic.md from one or more OUT.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor

from msflow import provenance, resistance, triaxial_options

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

SCRIPT = os.path.join(REPO, 'scripts', 'cyclic_triaxial.py')
CRITERIA = (('ru', 'N_L_ru'), ('double_amplitude', 'N_L_double_amplitude'))


#: CSR levels by state, from single runs of seed 1 at 10 Hz: the loose one's r_u stayed at its start value (0.19)
#: through 3 cycles at CSR 0.02, reached 0.35 in 20 cycles at 0.05, 0.40 in 3 at 0.1 and 0.95 in 2.5 at 0.2; the
#: medium one's rose by 0.006 a cycle at 0.2. The campaigns' seeds then liquefied within 4 to 13 cycles at the
#: loose 0.05 and 8 to 32 at the medium 0.2, so 0.02 and 0.1 were added. The dense state has none yet: give --csr.
LEVELS = {'loose': (0.02, 0.05, 0.07, 0.1, 0.15), 'medium': (0.1, 0.2, 0.25, 0.3, 0.35)}
#: The campaign's frequency [Hz]: twice cyclic_triaxial.py's default, to halve the cost of the runs that survive
#: 100 cycles; --frequencies measures what it changes at the largest CSR (doc/cyclic.md, "Loading rate").
FREQUENCY = 10.0


def parser():
    ap = argparse.ArgumentParser(prog='cyclic_resistance.py', description=__doc__.split('\n\n')[0])
    ap.add_argument('--state', choices=('loose', 'medium', 'dense'), default='medium')
    ap.add_argument('--csr', default=None, help='comma-separated CSR levels (4 or more; default by state)')
    ap.add_argument('--seeds', default='1,2,3')
    ap.add_argument('--modes', default='coupled,constant-volume',
                    help='cyclic_triaxial.py --mode values, comma-separated; the first prepares the specimens')
    ap.add_argument('--cell', choices=('cylinder', 'box'), default='cylinder')
    ap.add_argument('--frequency', type=float, default=FREQUENCY, help='load frequency [Hz] (default %g)' % FREQUENCY)
    ap.add_argument('--max-cycles', type=float, default=100)
    ap.add_argument('--stop-after', type=float, default=1.0,
                    help='cycles run after the first liquefaction criterion (default 1)')
    ap.add_argument('--frequencies', default='',
                    help='also run the first mode at the largest CSR, first seed, at these frequencies [Hz] '
                         '(comma-separated): does N_L depend on the rate?')
    ap.add_argument('--permeability', type=float, default=None,
                    help="k [m/s] of every run (default: cyclic_triaxial.py's, the paper's)")
    ap.add_argument('--fluid-modulus', type=float, default=None,
                    help="Ew [Pa] of every run (default: cyclic_triaxial.py's, the paper's; water: 2.2e9)")
    ap.add_argument('--engine', action='append', default=[], metavar='NAME=VALUE',
                    help='another attribute of every run\'s fluid engine (cyclic_triaxial.py --engine)')
    ap.add_argument('--jobs', type=int, default=2)
    ap.add_argument('--timeout', type=float, default=7200, help='seconds per run (default 7200)')
    ap.add_argument('--out', default=None)
    ap.add_argument('--resume', action='store_true', help='keep the runs of OUT/runs that have a summary.json')
    ap.add_argument('--quick', action='store_true', help='a smoke test: 2 levels x 1 seed, 1 cycle at most')
    ap.add_argument('--yade', default=shutil.which('yade') or 'yade')
    return ap


def check(args):
    if not args.csr and args.state not in LEVELS:
        raise SystemExit('--csr: no default levels for the %s state yet; give them' % args.state)
    args.levels = sorted(float(c) for c in args.csr.split(',')) if args.csr else list(LEVELS[args.state])
    if not (args.frequency > 0):
        raise SystemExit('--frequency: positive, got %r' % args.frequency)
    args.seed_list = [int(s) for s in args.seeds.split(',') if s.strip()]
    args.mode_list = [m for m in args.modes.split(',') if m.strip()]
    try:
        args.frequency_list = [float(f) for f in args.frequencies.split(',') if f.strip()]
    except ValueError:
        raise SystemExit('--frequencies: comma-separated numbers, got %r' % args.frequencies)
    if any(not f > 0 for f in args.frequency_list):
        raise SystemExit('--frequencies: positive frequencies')
    if args.quick:
        args.levels, args.seed_list, args.max_cycles = args.levels[-2:], args.seed_list[:1], 1.0
    if not args.levels or any(not (0 < c < 0.5) for c in args.levels):
        raise SystemExit('--csr: levels between 0 and 0.5, got %s' % args.csr)
    if len(args.levels) < 2 or not args.seed_list or not args.mode_list:
        raise SystemExit('needs two CSR levels or more, a seed and a mode')
    if args.jobs < 1:
        raise SystemExit('--jobs: at least 1')
    if args.permeability is not None and not args.permeability >= 0:
        raise SystemExit('--permeability: >= 0, got %r' % args.permeability)
    if args.fluid_modulus is not None and not args.fluid_modulus > 0:
        raise SystemExit('--fluid-modulus: > 0, got %r' % args.fluid_modulus)
    try:
        args.engine_extra = triaxial_options.engine_extra(args.engine)
    except ValueError as err:
        raise SystemExit(str(err))
    args.out = args.out or os.path.join('results', 'resistance_%s' % args.state)


def run_dir(args, mode, csr, seed, frequency=None):
    tail = '' if frequency is None else '_f%g' % frequency
    return os.path.join(args.out, 'runs', '%s_csr%g_seed%d%s' % (mode, csr, seed, tail))


def command(args, mode, csr, seed, specimen, frequency=None):
    cmd = [args.yade, '-n', '-x', SCRIPT, '--state', args.state, '--csr', repr(csr), '--seed', str(seed),
           '--mode', mode, '--cell', args.cell, '--max-cycles', repr(args.max_cycles), '--out',
           run_dir(args, mode, csr, seed, frequency), '--stop-after', repr(args.stop_after), '--no-colour']
    cmd += ['--frequency', repr(args.frequency if frequency is None else frequency)]
    if specimen:
        cmd += ['--specimen', specimen]
    if args.permeability is not None:
        cmd += ['--permeability', repr(args.permeability)]
    if args.fluid_modulus is not None:
        cmd += ['--fluid-modulus', repr(args.fluid_modulus)]
    for pair in args.engine:
        cmd += ['--engine', pair]
    return cmd


_PRINT = threading.Lock()


def say(line):
    """Print one progress line whole: the pool's threads would otherwise interleave a line and its newline."""
    with _PRINT:
        print(line, flush=True)


def launch(args, task):
    """Run one test (task: mode, csr, seed, specimen or None, frequency or None for the campaign's); returns
    (task, status, seconds)."""
    mode, csr, seed, specimen, frequency = task
    out = run_dir(args, mode, csr, seed, frequency)
    if args.resume and os.path.exists(os.path.join(out, 'summary.json')):
        say('  [kept]   %s' % os.path.basename(out))
        return task, 'ok', None
    os.makedirs(out, exist_ok=True)
    if os.path.exists(os.path.join(out, 'summary.json')):
        os.remove(os.path.join(out, 'summary.json'))
    env = dict(os.environ, OMP_NUM_THREADS='1')
    t0 = time.time()
    with open(os.path.join(out, 'run.log'), 'w') as log:
        try:
            rc = subprocess.run(command(args, mode, csr, seed, specimen, frequency), stdout=log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, env=env, timeout=args.timeout).returncode
            status = 'ok' if rc == 0 and os.path.exists(os.path.join(out, 'summary.json')) else 'failed (%d)' % rc
        except subprocess.TimeoutExpired:
            status = 'timeout'
    dt = time.time() - t0
    say('  [%6.0f s] %-40s %s' % (dt, os.path.basename(out), status))
    return task, status, dt


def run_all(args, tasks):
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        return list(pool.map(lambda t: launch(args, t), tasks))


def collect(args, statuses):
    rows = []
    for (mode, csr, seed, _, frequency), status, _ in statuses:
        path = os.path.join(run_dir(args, mode, csr, seed, frequency), 'summary.json')
        row = {'mode': mode, 'csr': csr, 'seed': seed, 'status': status}
        if os.path.exists(path):
            with open(path) as f:
                s = json.load(f)
            row.update({k: s.get(k) for k in ('N_L_ru', 'N_L_double_amplitude', 'cycles_run', 'e0_cell', 'e0_inner',
                                              'n_balls', 'q_lag_cycles', 'max_abs_terzaghi_residual',
                                              'inertia_number_median', 'wall_time_shear_s', 'engine_mode',
                                              'engine_every', 'frequency')})
            row['q_achieved_ratio'] = (s['q_amplitude_achieved'] / s['q_cyc']) if s.get('q_amplitude_achieved') else None
        rows.append(row)
    return rows


def analyse(args, rows):
    """Per mode and criterion: the levels, the fit and the checks."""
    out = {}
    for mode in args.mode_list:
        mine = [r for r in rows if r['mode'] == mode and r.get('cycles_run') is not None]
        per = {}
        for name, key in CRITERIA:
            runs = [{'csr': r['csr'], 'N_L': r[key], 'cycles_run': r['cycles_run']} for r in mine]
            table = resistance.levels(runs)
            liq = [(r['csr'], r['N_L']) for r in runs if r['N_L'] is not None and r['N_L'] > 0]
            fitted = resistance.fit([c for c, _ in liq], [n for _, n in liq]) if len(liq) >= 3 else None
            per[name] = {'levels': table, 'fit': fitted, 'monotonic': resistance.monotonic(table),
                         'csr_15': resistance.csr_at(fitted, 15)}
        out[mode] = per
    return out


def write_csv(path, rows):
    import csv
    keys = ['mode', 'csr', 'seed', 'status', 'N_L_ru', 'N_L_double_amplitude', 'cycles_run', 'q_achieved_ratio',
            'q_lag_cycles', 'max_abs_terzaghi_residual', 'inertia_number_median', 'e0_cell', 'e0_inner', 'n_balls',
            'frequency', 'engine_mode', 'engine_every', 'wall_time_shear_s']
    with open(path, 'w', newline='') as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction='ignore')
        w.writeheader()
        for r in rows:
            w.writerow({k: ('' if r.get(k) is None else r.get(k)) for k in keys})


def figure(path, state, rows, fits, max_cycles, ylabel='CSR = q_cyc / (2 sigma3\')'):
    """CSR against N_L (r_u criterion): each run a point, a survivor an arrow at the cycles it ran, each mode's
    fitted line (*fits*: mode -> criterion -> {'fit': ...}, as :func:`analyse` gives)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    import numpy as np
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for k, mode in enumerate(sorted({r['mode'] for r in rows})):
        colour = 'C%d' % k
        mine = [r for r in rows if r['mode'] == mode and r.get('cycles_run') is not None]
        liq = [r for r in mine if r['N_L_ru'] is not None]
        surv = [r for r in mine if r['N_L_ru'] is None]
        ax.plot([max(r['N_L_ru'], 1e-2) for r in liq], [r['csr'] for r in liq], 'o', color=colour, label=mode)
        if surv:
            ax.plot([r['cycles_run'] for r in surv], [r['csr'] for r in surv], '>', color=colour, mfc='none',
                    label='%s: not liquefied' % mode)
        f = fits.get(mode, {}).get('ru', {}).get('fit')
        if f and f.get('a'):
            n = np.logspace(np.log10(max(1e-2, min(r['N_L_ru'] for r in liq) / 2)), np.log10(max_cycles), 50)
            ax.plot(n, f['a'] * n ** -f['b'], '-', color=colour, lw=1,
                    label='CSR = %.3g N^-%.2f (b se %.2f)' % (f['a'], f['b'], f['b_se']))
    ax.set_xscale('log')
    ax.set_yscale('log')
    ax.set_xlabel('cycles to liquefaction N_L (r_u = 0.95)')
    ax.set_ylabel(ylabel)
    ax.set_title('%s: liquefaction resistance' % state)
    ax.grid(True, which='both', lw=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    args = parser().parse_args(argv)
    check(args)
    os.makedirs(args.out, exist_ok=True)
    t0 = time.time()
    first, top = args.mode_list[0], args.levels[-1]
    spec = {seed: os.path.join(run_dir(args, first, top, seed), 'specimen_settled.yade.gz') for seed in args.seed_list}
    print('%s: %d levels x %d seeds x %d modes, %d jobs; specimens from %s at CSR %g' % (
        args.state, len(args.levels), len(args.seed_list), len(args.mode_list), args.jobs, first, top), flush=True)
    statuses = run_all(args, [(first, top, seed, None, None) for seed in args.seed_list])
    later = [(mode, csr, seed, spec[seed] if os.path.exists(spec[seed]) else None, None)
             for mode in args.mode_list for csr in args.levels for seed in args.seed_list
             if (mode, csr) != (first, top)]
    seed = args.seed_list[0]
    study = [(first, top, seed, spec[seed] if os.path.exists(spec[seed]) else None, f) for f in args.frequency_list]
    statuses += run_all(args, later + study)
    rows = collect(args, statuses[:len(statuses) - len(study)])
    frequency_rows = collect(args, statuses[len(statuses) - len(study):])
    fits = analyse(args, rows)
    write_csv(os.path.join(args.out, 'resistance.csv'), rows)
    figure(os.path.join(args.out, 'resistance.png'), args.state, rows, fits, args.max_cycles)
    record = {'header': provenance.header(REPO, ['/usr/bin/python3', 'scripts/cyclic_resistance.py']
                                          + list(sys.argv[1:] if argv is None else argv)),
              'state': args.state, 'levels': args.levels, 'seeds': args.seed_list, 'modes': args.mode_list,
              'max_cycles': args.max_cycles, 'stop_after': args.stop_after, 'jobs': args.jobs,
              'permeability': args.permeability, 'fluid_modulus': args.fluid_modulus, 'engine_extra': args.engine_extra,
              'wall_time_s': time.time() - t0, 'rows': rows, 'fits': fits, 'frequency_study': frequency_rows}
    with open(os.path.join(args.out, 'resistance.json'), 'w') as f:
        json.dump(record, f, indent=1)
    for mode in args.mode_list:
        f = fits[mode]['ru']
        line = ', '.join('CSR %g: %s' % (lv['csr'], '%.2f' % lv['mean'] if lv['mean'] is not None else
                                         '%d/%d liquefied' % (lv['liquefied'], lv['runs'])) for lv in f['levels'])
        fit = f['fit']
        print('%s %s: N_L (r_u) %s; fit %s; monotonic %s' % (
            args.state, mode, line, 'b %.3f +- %.3f, a %.3g' % (fit['b'], fit['b_se'], fit['a'])
            if fit and fit.get('b') else 'none', f['monotonic']), flush=True)
    print('done in %.0f s; results in %s' % (time.time() - t0, args.out), flush=True)


if __name__ == '__main__':
    main()
