"""Does a cyclic test's N_L depend on the loading rate, and what makes it? One state, CSR and seed, run at several
frequencies with each of several variants of the fluid, on one settled specimen::

    /usr/bin/python3 scripts/cyclic_rate_study.py --state medium --csr 0.2 --seed 1 --frequencies 2.5,5,10,20
        [--variant NAME:PAIRS ...] [--hold 3] [--specimen FILE] [--jobs 2] [--out results/cyclic_rate]
        [--doc doc/notes/cyclic-rate.md]

A variant is a name and its runs' settings, ``NAME:PAIR,PAIR,...`` (``drag:relativeDrag=True``; ``paper:`` for
none). A pair is an engine attribute passed as ``--engine`` (and checked here as the scripts check it), except
``permeability=K`` and ``fluidModulus=E``, passed as ``--permeability`` and ``--fluid-modulus``, and ``mode=M``, the
runs' ``--mode`` (default coupled; ``cv:mode=constant-volume`` runs the dry shortcut, which has no fluid: is the
rate in the skeleton or in the fluid?). Default: the engine as the campaigns run it, and with Darcy's drag on the
balls' relative motion (``relativeDrag``): without it, a ball's motion through its cage reads as strain of its
measurement sphere, which Darcy's flow then evens out (doc/method.md section 5), a source of pore pressure that
may grow with the time the cycles take rather than their number.

Every run is ``scripts/cyclic_triaxial.py`` in a process of its own (``cyclic_resistance.launch``), stopped one cycle
after r_u 0.95 or at ``--max-cycles``; the first prepares and settles the specimen, the others load it (or all load
``--specimen``). Writes OUT/<variant>/... (the runs), OUT/rate.json and the markdown page ``--doc``: N_L, the time
to it, the inertia number and the achieved deviator per run.
"""
import argparse
import json
import os
import sys
import time
from types import SimpleNamespace

import cyclic_resistance as campaign
from msflow import provenance, triaxial_options
from msflow.resistance import RU_LIQUEFIED

REPO = campaign.REPO
DEFAULT_VARIANTS = ('paper:', 'drag:relativeDrag=True')
HOLD_CSR, HOLD_FREQUENCY = 0.002, 10.0   #: --hold's load: too small for its cycles to liquefy the specimen


def parser():
    ap = argparse.ArgumentParser(prog='cyclic_rate_study.py', description=__doc__.split('\n\n')[0])
    ap.add_argument('--state', choices=('loose', 'medium', 'dense'), default='medium')
    ap.add_argument('--csr', type=float, default=0.2)
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--frequencies', default='2.5,5,10,20', help='load frequencies [Hz], comma-separated')
    ap.add_argument('--variant', action='append', default=[], metavar='NAME:PAIRS',
                    help='a variant of the fluid, NAME:PAIR,PAIR,... (the module docstring; repeatable; '
                         'default: %s)' % ' and '.join(DEFAULT_VARIANTS))
    ap.add_argument('--cell', choices=('cylinder', 'box'), default='cylinder')
    ap.add_argument('--specimen', default=None,
                    help="a settled specimen every run loads (another study's specimen_settled.yade.gz, so that the "
                         "two compare on one packing; default: the first run prepares it)")
    ap.add_argument('--max-cycles', type=float, default=100)
    ap.add_argument('--hold', type=float, default=0.0, metavar='SECONDS',
                    help='also run each variant for this long at %g Hz and CSR %g, a load too small for its cycles '
                         'to liquefy the specimen: pore pressure that builds there is a creep (default 0: none)'
                    % (HOLD_FREQUENCY, HOLD_CSR))
    ap.add_argument('--jobs', type=int, default=2)
    ap.add_argument('--timeout', type=float, default=7200, help='seconds per run (default 7200)')
    ap.add_argument('--out', default=os.path.join('results', 'cyclic_rate'))
    ap.add_argument('--doc', default=None, help='the markdown page to write (default: none)')
    ap.add_argument('--resume', action='store_true', help='keep the runs that have a summary.json')
    ap.add_argument('--yade', default=campaign.shutil.which('yade') or 'yade')
    return ap


def variants(texts):
    """[(name, pairs)] of the --variant texts: NAME:PAIR,PAIR... (module docstring), checked as the scripts
    check them."""
    out = []
    for text in texts or DEFAULT_VARIANTS:
        name, sep, rest = text.partition(':')
        if not sep or not name or '/' in name:
            raise SystemExit('--variant: NAME:PAIRS, got %r' % text)
        pairs = [p.strip() for p in rest.split(',') if p.strip()]
        try:
            own = options(pairs)
            triaxial_options.engine_extra(own['engine'])
            if own['mode'] not in triaxial_options.FLUID_MODES + ('constant-volume',):
                raise ValueError('mode: one of %s or constant-volume, got %r' % (
                    ', '.join(triaxial_options.FLUID_MODES), own['mode']))
            if own['mode'] == 'constant-volume' and (own['engine'] or own['permeability'] is not None
                                                     or own['fluidModulus'] is not None):
                raise ValueError('constant-volume has no fluid engine: no other pairs')
        except ValueError as err:
            raise SystemExit('--variant %s: %s' % (name, err))
        out.append((name, pairs))
    if len({n for n, _ in out}) != len(out):
        raise SystemExit('--variant: two variants of one name')
    return out



def options(pairs):
    """A variant's *pairs* as the runs' options: {'mode', 'permeability' and 'fluidModulus' (None: the script's),
    'engine' (the other pairs)}."""
    own = {'mode': 'coupled', 'permeability': None, 'fluidModulus': None, 'engine': []}
    for p in pairs:
        name, _, value = p.partition('=')
        if name == 'mode':
            own['mode'] = value.strip('\'"')
        elif name in ('permeability', 'fluidModulus'):
            try:
                own[name] = float(value)
            except ValueError:
                raise ValueError('%s: a number, got %r' % (name, value)) from None
            if not (own[name] > 0 if name == 'fluidModulus' else own[name] >= 0):
                raise ValueError('%s: %s, got %r' % (name, '> 0' if name == 'fluidModulus' else '>= 0', value))
        else:
            own['engine'].append(p)
    return own


def run_args(args, name, pairs, max_cycles=None):
    """The namespace cyclic_resistance's command and launch read, for variant *name*'s runs (to *max_cycles*, or
    the study's)."""
    own = options(pairs)
    return SimpleNamespace(
        mode=own['mode'], yade=args.yade, state=args.state, cell=args.cell, max_cycles=max_cycles or args.max_cycles,
        stop_after=1.0, frequency=None, out=os.path.join(args.out, name), resume=args.resume, timeout=args.timeout,
        permeability=own['permeability'], fluid_modulus=own['fluidModulus'], engine=own['engine'])


def row(args, name, pairs, csr, frequency, status):
    r = run_args(args, name, pairs)
    path = os.path.join(campaign.run_dir(r, r.mode, csr, args.seed, frequency), 'summary.json')
    out = {'variant': name, 'mode': r.mode, 'csr': csr, 'frequency': frequency, 'status': status}
    if os.path.exists(path):
        with open(path) as f:
            s = json.load(f)
        n, final = s.get('N_L_ru'), s['final']
        # the run's own timing (preparation and cycles), so that a run kept by --resume keeps its figure
        out['wall_s'] = (s.get('wall_time_preparation_s') or 0.0) + (s.get('wall_time_shear_s') or 0.0)
        out['ev_at_N_L'] = strain_at_liquefaction(os.path.dirname(path), s['confining_stress'])
        out.update(time_run=s.get('cycles_run') / frequency, ru_final=final['pore_pressure'] / s['confining_stress'],
                   N_L=n, cycles_run=s.get('cycles_run'), time_to_N_L=None if n is None else n / frequency,
                   inertia=s.get('inertia_number_median'), e0_cell=s.get('e0_cell'), engine_every=s.get('engine_every'),
                   engine_extra=s.get('engine_extra'), permeability=s.get('permeability'),
                   fluid_modulus=s.get('fluid_modulus'),
                   q_ratio=s['q_amplitude_achieved'] / s['q_cyc'] if s.get('q_amplitude_achieved') else None)
    return out


def strain_at_liquefaction(run, confining):
    """The cell's volumetric strain (compression positive) at the first history row with r_u >= 0.95, or None:
    what the skeleton closed in the cell contracted by to make that pressure (u / Ew with the paper's law)."""
    import csv
    with open(os.path.join(run, 'history.csv')) as f:
        for h in csv.DictReader(f):
            if float(h['pore_pressure']) >= RU_LIQUEFIED * confining:
                return float(h['volumetric_strain'])
    return None


def page(record):
    def f(x, spec):
        return '-' if x is None else spec % x

    def attributes(r):
        if r.get('mode') == 'constant-volume':
            return 'constant-volume, no fluid'
        extra = ', '.join('%s=%s' % kv for kv in sorted((r.get('engine_extra') or {}).items()))
        return 'Ew %s Pa, k %s m/s%s' % (f(r.get('fluid_modulus'), '%.3g'), f(r.get('permeability'), '%.3g'),
                                         ', ' + extra if extra else '')

    def wall(r):
        return f(r.get('wall_s'), '%.0f') if r['status'] == 'ok' else r['status']
    rows = [r for r in record['rows'] if r['csr'] == record['csr']]
    held = [r for r in record['rows'] if r['csr'] != record['csr']]
    lines = ['# Cyclic tests: N_L against the loading rate, by variant of the fluid', '', record['header'],
             '%s %s, seed %d, CSR %g (sine), runs stopped one cycle after r_u 0.95 or at %g cycles, all on one '
             'settled specimen (void ratio %s); wall times with %d runs at a time on this machine.' % (
                 record['state'], record['cell'], record['seed'], record['csr'], record['max_cycles'],
                 f(record['rows'][0].get('e0_cell'), '%.3f'), record['jobs'])
             + (' The specimen: %s.' % record['specimen'] if record.get('specimen') else ''), '',
             '| variant (fluid) | frequency [Hz] | N_L (r_u 0.95) | time to N_L [s] | median inertia number '
             '| q achieved / q_cyc | volumetric strain at N_L | fluid update every | wall time [s] |',
             '|---|---|---|---|---|---|---|---|---|']
    for r in rows:
        n = f(r.get('N_L'), '%.2f') if r.get('N_L') is not None else '> %s' % f(r.get('cycles_run'), '%.0f')
        lines.append('| %s (%s) | %g | %s | %s | %s | %s | %s | %s | %s |' % (
            r['variant'], attributes(r), r['frequency'], n, f(r.get('time_to_N_L'), '%.2f'),
            f(r.get('inertia'), '%.2g'),
            f(r.get('q_ratio'), '%.2f'), f(r.get('ev_at_N_L'), '%.2g'), f(r.get('engine_every'), '%d'), wall(r)))
    if held:
        lines += ['', 'Held at CSR %g and %g Hz, a load too small to liquefy the specimen: pore pressure that builds '
                  'there is the skeleton creeping, not the cycles\' doing.' % (HOLD_CSR, HOLD_FREQUENCY), '',
                  '| variant (fluid) | time loaded [s] | r_u at the end | r_u per second | wall time [s] |',
                  '|---|---|---|---|---|']
        for r in held:
            t, ru = r.get('time_run'), r.get('ru_final')
            lines.append('| %s (%s) | %s | %s | %s | %s |' % (
                r['variant'], attributes(r), f(t, '%.2f'), f(ru, '%.2g'),
                f(ru / t if ru is not None and t else None, '%.2g'), wall(r)))
    lines += ['', 'Wall time of this invocation of the study: %.0f s (the runs\' own times are in the tables; '
              '--resume keeps the runs that have a summary).' % record['wall_time_s'], '']
    return '\n'.join(lines)


def later_runs(args, var, freqs):
    """(variant, pairs, csr, frequency, cycles or None) of the runs after the first (the first variant at the
    highest frequency): the holds first, being the longest."""
    runs = [(name, pairs, args.csr, fr, None) for name, pairs in var for fr in freqs
            if (name, fr) != (var[0][0], freqs[0])]
    if args.hold > 0:
        runs = [(name, pairs, HOLD_CSR, HOLD_FREQUENCY, args.hold * HOLD_FREQUENCY) for name, pairs in var] + runs
    return runs


def main(argv=None):
    args = parser().parse_args(argv)
    try:
        freqs = [float(x) for x in args.frequencies.split(',') if x.strip()]
    except ValueError:
        raise SystemExit('--frequencies: comma-separated numbers, got %r' % args.frequencies)
    if not freqs or any(not x > 0 for x in freqs) or not 0 < args.csr < 0.5 or args.jobs < 1 or not args.hold >= 0:
        raise SystemExit('--frequencies positive, --csr in (0, 0.5), --jobs at least 1, --hold >= 0')
    var = variants(args.variant)
    t0 = time.time()
    command = ['/usr/bin/python3', 'scripts/cyclic_rate_study.py'] + list(sys.argv[1:] if argv is None else argv)
    header = provenance.header(REPO, command)  # at the start: a script changed while it runs is not this one
    freqs = sorted(freqs, reverse=True)  # the fastest first: it prepares the specimen soonest
    if args.specimen and not os.path.exists(args.specimen):
        raise SystemExit('--specimen: no file %s' % args.specimen)
    first = run_args(args, var[0][0], var[0][1])
    done = [campaign.launch(first, (first.mode, args.csr, args.seed, args.specimen, freqs[0]))]
    specimen = args.specimen or os.path.join(campaign.run_dir(first, first.mode, args.csr, args.seed, freqs[0]),
                                             'specimen_settled.yade.gz')
    if not os.path.exists(specimen):
        raise SystemExit('the first run left no settled specimen (%s); see its run.log' % specimen)
    tasks = later_runs(args, var, freqs)
    with campaign.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        def launch(t):
            return campaign.launch(run_args(args, t[0], t[1], t[4]),
                                   (options(t[1])['mode'], t[2], args.seed, specimen, t[3]))
        done += list(pool.map(launch, tasks))
    keys = [(var[0][0], var[0][1], args.csr)] + [(t[0], t[1], t[2]) for t in tasks]
    rows = sorted((row(args, name, pairs, csr, task[4], status)
                   for (name, pairs, csr), (task, status, _) in zip(keys, done)),
                  key=lambda r: ([n for n, _ in var].index(r['variant']), r['csr'], r['frequency']))
    record = {'header': header, 'state': args.state, 'cell': args.cell, 'csr': args.csr, 'seed': args.seed,
              'max_cycles': args.max_cycles, 'hold': args.hold, 'specimen': args.specimen, 'jobs': args.jobs,
              'variants': var, 'rows': rows, 'wall_time_s': time.time() - t0}
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, 'rate.json'), 'w') as fh:
        json.dump(record, fh, indent=1)
    text = page(record)
    if args.doc:
        with open(args.doc, 'w') as fh:
            fh.write(text)
    print(text, flush=True)


if __name__ == '__main__':
    main()
