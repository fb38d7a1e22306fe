"""Validation of the undrained triaxial tests against the reference paper; writes doc/validation.md.

    /usr/bin/python3 scripts/validate_triaxial.py [--jobs 2] [--seeds 1,2,3] [--strain 0.2] [--out results/validation]
                                                  [--doc doc/validation.md] [--report-only] [--graded 0.3]
                                                  [--dense-gap]

Runs, each as its own ``yade -n -x scripts/triaxial_<state>.py`` process (``--jobs`` at a time):
  * loose and dense, every seed, the full method (``--mode coupled``), cylindrical cell;
  * seed 1 again with the paper's wall friction 0.6 on the lateral wall too;
  * seed 1, the same specimens: constant volume without fluid, and the coupled method with the fluid
    modulus x10 and x100 (the cross-check: the fluid-coupled path must approach the constant-volume one);
  * seed 1 without the fluid engine (drained, lateral stress held), for the wall times.
``--graded FUZZ`` runs instead loose and dense on every seed with graded balls (``--rRelFuzz FUZZ``) into
``--graded-out``; the report then has a section on them, under the provenance of their own run. ``--dense-gap`` runs instead the
dense test with one change at a time (:mod:`dense_gap`), from the main run's specimens, into ``--dense-gap-out``.
Then writes the tables, figures (doc/figures/validation/) and doc/validation.md from what the runs wrote.
``--report-only`` redraws from existing results.
"""
import argparse
import concurrent.futures
import json
import os
import subprocess
import sys
import time

import dense_gap
from msflow import provenance
from validation_report import EW, ROOT, SENSITIVITY, report  # (scripts/ is on sys.path: this script's folder)

HERE = os.path.dirname(os.path.abspath(__file__))


def job_list(seeds, strain, cross_strain):
    jobs = []  # (name, state, options, needs the specimen of)
    for state in ('loose', 'dense'):
        for seed in seeds:
            jobs.append(('%s_seed%d' % (state, seed), state, ['--seed', str(seed), '--strain', str(strain)], None))
    for state in ('loose', 'dense'):
        base = '%s_seed%d' % (state, seeds[0])
        common = ['--strain', str(cross_strain), '--vtk', '0']
        jobs.append(('%s_paper_wall_friction' % state, state, ['--lateral-friction', '0.6', '--strain', str(strain),
                                                               '--vtk', '0'], base))
        jobs.append(('%s_constant_volume' % state, state, ['--mode', 'constant-volume'] + common, base))
        for factor in (10, 100):
            jobs.append(('%s_Ew_x%d' % (state, factor), state, ['--fluid-modulus', repr(EW * factor)] + common, base))
        jobs.append(('%s_dry' % state, state, ['--mode', 'dry', '--strain', str(strain), '--vtk', '0'], base))
    jobs += sensitivity_jobs(seeds[0], strain)
    return jobs


#: The seed-1 runs again with one thing changed that leaves the physics alone: is a figure the code's, or chaos?
def sensitivity_jobs(seed, strain):
    return [(name, state, options + ['--strain', str(strain), '--vtk', '0'], '%s_seed%d' % (state, seed), yade_args)
            for name, state, options, yade_args, _ in SENSITIVITY]


def graded_jobs(seeds, strain, fuzz):
    """Loose and dense on every seed with graded balls, radii uniform in r (1 +- *fuzz*), as makeCloud draws them."""
    return [('%s_seed%d' % (state, seed), state, ['--seed', str(seed), '--strain', str(strain), '--rRelFuzz', repr(fuzz),
                                                  '--vtk', '0'], None)
            for state in ('loose', 'dense') for seed in seeds]


def run_job(out, job):
    name, state, options, base = job[:4]
    yade_args = job[4] if len(job) > 4 else []
    d = os.path.join(out, name)
    os.makedirs(d, exist_ok=True)
    cmd = (['yade', '-n', '-x'] + yade_args + [os.path.join(HERE, 'triaxial_%s.py' % state), '--out', d,
                                                '--progress', '0.05'] + options)
    if base:  # another run's name in *out*, or a specimen's path
        cmd += ['--specimen', base if os.path.isabs(base) else os.path.join(out, base, 'specimen.yade.gz')]
    t0 = time.time()
    with open(os.path.join(d, 'log.txt'), 'w') as log:
        rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT)
    print('validate_triaxial: %-28s %s in %.0f s' % (name, 'done' if rc == 0 else 'FAILED (rc %d)' % rc,
                                                    time.time() - t0), flush=True)
    return name, rc


def run_all(out, jobs, workers):
    first = [j for j in jobs if j[3] is None or os.path.isabs(j[3])]  # (a path: a specimen of an earlier run)
    later = [j for j in jobs if j not in first]
    with concurrent.futures.ThreadPoolExecutor(workers) as pool:
        failed = [n for n, rc in pool.map(lambda j: run_job(out, j), first) if rc]
        failed += [n for n, rc in pool.map(lambda j: run_job(out, j), later) if rc]
    return failed


# -- reading ---------------------------------------------------------------------------------------------
def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--jobs', type=int, default=2)
    ap.add_argument('--seeds', default='1,2,3')
    ap.add_argument('--strain', type=float, default=0.2)
    ap.add_argument('--cross-strain', type=float, default=0.2)
    ap.add_argument('--out', default=os.path.join(ROOT, 'results', 'validation'))
    ap.add_argument('--doc', default=os.path.join(ROOT, 'doc', 'validation.md'))
    ap.add_argument('--report-only', action='store_true')
    ap.add_argument('--graded', type=float, default=None, metavar='FUZZ',
                    help='run only the graded specimens (radii r (1 +- FUZZ)), into --graded-out, then report everything')
    ap.add_argument('--graded-out', default=os.path.join(ROOT, 'results', 'validation-graded'))
    ap.add_argument('--dense-gap', action='store_true',
                    help='run only the dense test with one change at a time (scripts/dense_gap.py), from the specimens '
                         'of --out, into --dense-gap-out, then report everything')
    ap.add_argument('--dense-gap-out', default=os.path.join(ROOT, 'results', 'validation-dense-gap'))
    args = ap.parse_args()
    seeds = [int(s) for s in args.seeds.split(',')]
    if not args.report_only:
        if args.graded is not None and args.dense_gap:
            ap.error('--graded and --dense-gap: one set of runs at a time')
        out = args.graded_out if args.graded is not None else args.dense_gap_out if args.dense_gap else args.out
        jobs = (graded_jobs(seeds, args.strain, args.graded) if args.graded is not None
                else dense_gap.jobs(seeds, args.strain, args.out) if args.dense_gap
                else job_list(seeds, args.strain, args.cross_strain))
        t0 = time.time()
        header = provenance.header(ROOT, ['/usr/bin/python3', 'scripts/validate_triaxial.py'] + sys.argv[1:])
        failed = run_all(out, jobs, args.jobs)
        wall = time.time() - t0
        print('validate_triaxial: all runs in %.0f s%s' % (wall, '; FAILED: ' + ', '.join(failed) if failed else ''))
        with open(os.path.join(out, 'run_info.json'), 'w') as f:
            json.dump({'header': header, 'wall_time': '%.0f min' % (wall / 60), 'cores': os.cpu_count(),
                       'jobs': '%d runs at a time' % args.jobs,
                       'omp_threads': os.environ.get('OMP_NUM_THREADS', "YADE's default"),
                       'rRelFuzz': args.graded, 'failed': failed}, f, indent=1)
    report(args.out, args.doc, seeds, args.strain, args.cross_strain, args.graded_out, args.dense_gap_out)


if __name__ == '__main__':
    sys.exit(main())
