"""msflow against YADE's FlowEngine (DEM-PFV) and the constant-volume method: speed against accuracy,
stability and scaling, on the paper's box specimen, in one command.

    OMP_NUM_THREADS=1 yade -n -x scripts/compare_flowengine.py            # full: under an hour on 2 cores
    OMP_NUM_THREADS=1 yade -n -x scripts/compare_flowengine.py --quick    # smoke: ~2 min

It writes ``<out>/comparison.md``, the figures ``<out>/figures/comparison/*.png`` and the raw results
``<out>/figures/comparison/*.csv`` (``<out>`` defaults to the repository's ``doc/``; ``--quick`` writes to
``/tmp/msflow-comparison-quick`` unless ``--out`` is given).  Every run is a separate YADE process (this script
with ``--worker``), so that a segfault or an abort is recorded as 'crashed' and the comparison carries on.  The
report is the package ``scripts/comparison`` next to this script (``--report-from`` rewrites it alone).

What is run (see the CONFIG table below for the numbers of each mode):
  1. the loose and dense box specimens of the paper (msflow.specimen.prepare), saved once;
  2. undrained shear at 0.01 m/s of each with every method: dry drained, constant volume, msflow auto and the
     coupled method at several update intervals, FlowEngine at its default, a coarse and its finest settings;
  3. stability maps: msflow (update interval x fluid modulus, with and without Darcy sub-stepping) and
     FlowEngine (time step x fluid modulus), short runs of the loose specimen;
  4. scaling: cost per ball-step on dry boxes of about 200, 2,000 and 20,000 balls (msflow.benchmark_scene).
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import time

# Under ``yade -x`` the script is exec'd with YADE's own globals, where __file__ is /usr/bin/yade: take this file's
# path from the code object instead.
SCRIPT = os.path.abspath((lambda: None).__code__.co_filename)
HERE = os.path.dirname(SCRIPT)
REPO = os.path.dirname(HERE)
# The report is a package next to this script, not part of the installed msflow, and yade -x does not put the
# script's directory on the path.
sys.path.insert(0, HERE)

from comparison.lookup import (AUTO, COUPLED_EVERY_1, CV, DRY, DRY_AGAIN, FLOWENGINE_FINEST, NOISE,  # noqa: E402
                               coupled, flowengine)

MSFLOW_REF, FLOWENGINE_REF = COUPLED_EVERY_1, FLOWENGINE_FINEST

CONFIG = {
    'full': dict(
        scenes=['loose', 'dense'], seed=1, strain=0.10, points=50,
        methods=[DRY, CV, AUTO, NOISE, coupled(1), coupled(5), coupled(20), coupled(50), flowengine('default'),
                 flowengine('finest'), DRY_AGAIN],
        loose_extra_methods=[coupled(20, cellVolumeConstraint=False), flowengine('coarse')],
        map_steps=4000, map_moduli=[1, 10, 30, 100, 1000],
        map_msflow=[AUTO, coupled(0), coupled(1), coupled(5), coupled(20), coupled(50)],
        map_substepping=[True, False], map_dt=[0.5, 1.0, 2.0], map_multithread=True,
        scaling=[(200, 3000), (2000, 1000), (20000, 150)], scaling_consolidate_steps=10000,
        scaling_methods=[DRY, AUTO, coupled(1), coupled(20), flowengine('default')],
        shear_timeout=1500, map_timeout=180, scaling_timeout=1500, lateral_friction=0.0, jobs=2),
    'quick': dict(
        scenes=['loose'], seed=1, strain=0.01, points=20,
        methods=[DRY, CV, AUTO, NOISE, coupled(1), coupled(20), flowengine('default'), flowengine('finest')],
        map_steps=1000, map_moduli=[1, 1000], map_msflow=[AUTO, coupled(50)], map_substepping=[True],
        map_dt=[1.0], scaling=[(200, 1000)], scaling_consolidate_steps=2000,
        scaling_methods=[DRY, AUTO, coupled(1), flowengine('default')],
        shear_timeout=300, map_timeout=120, scaling_timeout=300, lateral_friction=0.0, jobs=2),
}


# --- worker side (inside a YADE process of its own) ----------------------------------------------
def worker(job_path, result_path):
    with open(job_path) as f:
        job = json.load(f)
    from msflow import comparison_runs as runs
    kind = job.pop('type')
    if kind == 'prepare':
        res = runs.prepare(**job)
    elif kind == 'shear':
        res = runs.shear(**job)
    elif kind == 'scaling':
        res = runs.scaling(partial_path=result_path + '.partial', **job)
    else:
        raise ValueError(kind)
    from yade import O, config
    res['process'] = {'threads': O.numThreads, 'yade_version': config.version}
    with open(result_path, 'w') as f:
        json.dump(res, f)


# --- driver side ---------------------------------------------------------------------------------
class Driver(object):
    """Runs jobs in YADE subprocesses and keeps a log of what happened."""

    def __init__(self, work, yade):
        self.work, self.yade, self.count = work, yade, 0
        os.makedirs(work, exist_ok=True)

    def run(self, job, timeout, name):
        self.count += 1
        return self._run(self.count, job, timeout, name)

    def run_all(self, tasks, jobs, reuse=False):
        """Run (job, timeout, name) *tasks* on *jobs* worker processes at a time; results in task order. With
        *reuse*, a task whose result an earlier run of the same task list left in the work folder is not run again
        (its status and wall time as that run recorded them; None where it recorded none)."""
        numbered = []
        for task in tasks:
            self.count += 1
            numbered.append((self.count,) + tuple(task))
        done = {t[0]: self._reused(t[0], t[3]) for t in numbered} if reuse else {}
        todo = [t for t in numbered if done.get(t[0]) is None]
        if jobs <= 1:
            ran = [self._run(*t) for t in todo]
        else:
            from concurrent.futures import ThreadPoolExecutor
            with ThreadPoolExecutor(max_workers=jobs) as pool:
                ran = list(pool.map(lambda t: self._run(*t), todo))
        done.update({t[0]: r for t, r in zip(todo, ran)})
        return [done[t[0]] for t in numbered]

    def _base(self, number, name):
        return os.path.join(self.work, '%03d-%s' % (number, name))

    def _reused(self, number, name):
        """(status, message, result, wall time) of task *number* from an earlier run, or None."""
        base = self._base(number, name)
        if not os.path.exists(base + '.result.json'):
            return None
        with open(base + '.result.json') as f:
            res = json.load(f)
        status = {'status': 'ok', 'message': '', 'elapsed': None}
        if os.path.exists(base + '.status.json'):
            with open(base + '.status.json') as f:
                status = json.load(f)
        print('  [reused] %-60s %s' % (name, status['status']), flush=True)
        return status['status'], status['message'], res, status['elapsed']

    def _run(self, number, job, timeout, name):
        base = self._base(number, name)
        job_path, result_path, log_path = base + '.job.json', base + '.result.json', base + '.log'
        for p in (result_path, result_path + '.partial'):
            if os.path.exists(p):
                os.remove(p)
        with open(job_path, 'w') as f:
            json.dump(job, f)
        env = dict(os.environ)
        env.setdefault('OMP_NUM_THREADS', '1')
        t0 = time.time()
        status, message = 'ok', ''
        with open(log_path, 'w') as log:
            try:
                proc = subprocess.run([self.yade, '-n', '-x', SCRIPT, '--worker', job_path, result_path], stdout=log,
                                      stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, env=env, timeout=timeout)
                if proc.returncode != 0 or not os.path.exists(result_path):
                    status = 'crashed'
                    message = 'process ended with code %d%s' % (proc.returncode, _tail(log_path))
            except subprocess.TimeoutExpired:
                status, message = 'timeout', 'no result within %d s' % timeout
        elapsed = time.time() - t0
        res = None
        if os.path.exists(result_path):
            with open(result_path) as f:
                res = json.load(f)
        elif os.path.exists(result_path + '.partial'):
            with open(result_path + '.partial') as f:
                res = json.load(f)
        print('  [%6.1f s] %-60s %s %s' % (elapsed, name, status, message[:120]), flush=True)
        with open(base + '.status.json', 'w') as f:
            json.dump({'status': status, 'message': message, 'elapsed': elapsed}, f)
        return status, message, res, elapsed


def _tail(path, n=3):
    try:
        with open(path) as f:
            lines = [l.strip() for l in f.read().splitlines() if l.strip()]
        return ': ' + ' | '.join(lines[-n:]) if lines else ''
    except OSError:
        return ''


def _failed_run(method, status, message, extra=None):
    from msflow.comparison_methods import label
    out = {'method': method, 'label': label(method), 'status': status, 'message': message, 'rows': []}
    out.update(extra or {})
    return out


def _config(args):
    """The mode's CONFIG with the command line's overrides."""
    cfg = dict(CONFIG['quick' if args.quick else 'full'])
    for key in ('strain', 'map_steps', 'jobs', 'lateral_friction'):
        if getattr(args, key) is not None:
            cfg[key] = getattr(args, key)
    if args.scenes:
        cfg['scenes'] = args.scenes.split(',')
    if args.scaling is not None:
        cfg['scaling'] = [tuple(int(v) for v in s.split(':')) for s in args.scaling.split(',') if s]
    return cfg


def drive(args):
    """Run every job of the comparison, keep the results in ``<work>/results.json`` and write the report."""
    cfg = _config(args)
    mode = 'quick' if args.quick else 'full'
    out = os.path.abspath(args.out or (os.path.join(REPO, 'doc') if not args.quick else '/tmp/msflow-comparison-quick'))
    work = os.path.abspath(args.work or os.path.join('/tmp', 'msflow-comparison-work-' + mode))
    drv = Driver(work, args.yade or os.environ.get('YADE') or shutil.which('yade') or 'yade')
    t_start = time.time()
    results = {'mode': mode, 'config': cfg, 'command': args.command, 'specimens': {}, 'shear': {},
               'map_msflow': [], 'map_flowengine': [], 'scaling': [], 'timings': {}}
    from msflow import provenance
    results['code_state'] = provenance.code_state(REPO)
    results['load_average'] = {'start': list(os.getloadavg())}
    # the workers get OMP_NUM_THREADS=1 unless it is set (Driver._run); each records its own thread count
    results['machine'] = {'cpu_count': os.cpu_count(), 'omp_num_threads': os.environ.get('OMP_NUM_THREADS')}
    print('compare_flowengine: %s mode, work files in %s' % (mode, work), flush=True)
    for job, timing in ((prepare_specimens, 'specimens_s'), (shear_all, 'shear_s'), (stability_maps, 'maps_s'),
                        (scaling_boxes, 'scaling_s')):
        t0 = time.time()
        job(drv, cfg, results)
        results['timings'][timing] = time.time() - t0
    results['timings']['total_s'] = time.time() - t_start
    results['finished'] = time.time()
    results['load_average']['end'] = list(os.getloadavg())
    with open(os.path.join(work, 'results.json'), 'w') as f:
        json.dump(results, f)
    path = write_report(results, out)
    print('compare_flowengine: wrote %s in %.0f s' % (path, time.time() - t_start), flush=True)
    return results


def write_report(results, out):
    """The report in *out* from *results*; imported here, not at the top, as the workers do not need it."""
    from comparison import report
    return report.write(results, out, MSFLOW_REF, FLOWENGINE_REF)


def prepare_specimens(drv, cfg, results):
    """1. The specimens, saved once: a specimen that cannot be prepared stops the comparison."""
    for state in cfg['scenes']:
        path = os.path.join(drv.work, '%s.yade.gz' % state)
        st, msg, res, _ = drv.run({'type': 'prepare', 'state': state, 'seed': cfg['seed'], 'path': path}, 600,
                                  'prepare-' + state)
        if st != 'ok':
            raise RuntimeError('could not prepare the %s specimen: %s' % (state, msg))
        results['specimens'][state] = res


def shear_all(drv, cfg, results):
    """2. Shear of every specimen with every method; a run that fails is kept with its status."""
    tasks, owners = [], []
    for state in cfg['scenes']:
        results['shear'][state] = []
        for method in cfg['methods'] + (cfg.get('loose_extra_methods', []) if state == 'loose' else []):
            job = {'type': 'shear', 'specimen_path': results['specimens'][state]['path'], 'method': method,
                   'strain': cfg['strain'], 'points': cfg['points'], 'stress_factor': None,
                   'lateral_friction': cfg['lateral_friction']}
            tasks.append((job, cfg['shear_timeout'], 'shear-%s-%s' % (state, _slug(method))))
            owners.append((state, method))
    for (state, method), (st, msg, res, el) in zip(owners, drv.run_all(tasks, cfg['jobs'])):
        if st != 'ok':
            res = _failed_run(method, st, msg)
        res['process_s'] = el
        results['shear'][state].append(res)


def stability_maps(drv, cfg, results):
    """3. The stability maps, on the loose specimen (or the first scene)."""
    state = 'loose' if 'loose' in cfg['scenes'] else cfg['scenes'][0]
    spec_path = results['specimens'][state]['path']
    tasks, cells = _msflow_map_tasks(cfg, spec_path)
    more_tasks, more_cells = _flowengine_map_tasks(cfg, spec_path)
    for (key, method, coords), (st, msg, res, el) in zip(cells + more_cells, drv.run_all(tasks + more_tasks,
                                                                                         cfg['jobs'])):
        results[key].append(_map_cell(method, st, msg, res, el, **coords))


def _map_job(cfg, spec_path, method, mult, **extra):
    return dict({'type': 'shear', 'specimen_path': spec_path, 'method': method, 'strain': 1.0, 'points': 10,
                 'max_steps': cfg['map_steps'], 'multipliers': {'modulus': mult}}, **extra,
                lateral_friction=cfg['lateral_friction'])


def _msflow_map_tasks(cfg, spec_path):
    """msflow's map: update interval x fluid modulus, with and without Darcy sub-stepping."""
    tasks, cells = [], []
    for sub in cfg['map_substepping']:
        for method in cfg['map_msflow']:
            for mult in cfg['map_moduli']:
                m = dict(method, substepping=sub)
                tasks.append((_map_job(cfg, spec_path, m, mult), cfg['map_timeout'], 'map-%s-x%g' % (_slug(m), mult)))
                cells.append(('map_msflow', m, dict(modulus=mult, dt=1.0, substepping=sub)))
    return tasks, cells


def _flowengine_map_tasks(cfg, spec_path):
    """FlowEngine's map: time step x fluid modulus, with the dry control at each time step."""
    tasks, cells = [], []
    for dt in cfg['map_dt']:
        extra = [(flowengine('default', multithread=True), [1])] if dt == 1.0 and cfg.get('map_multithread') else []
        for method, moduli in [(DRY, [1]), (flowengine('default'), cfg['map_moduli'])] + extra:
            for mult in moduli:
                job = _map_job(cfg, spec_path, method, mult, dt_multiplier=dt)
                tasks.append((job, cfg['map_timeout'], 'map-%s-dt%g-x%g' % (_slug(method), dt, mult)))
                cells.append(('map_flowengine', method, dict(modulus=mult, dt=dt)))
    return tasks, cells


def scaling_boxes(drv, cfg, results):
    """4. Scaling on dry boxes, one process per size (run alone: their costs are the figure); the methods a
    failed process did not reach are kept as missing."""
    from msflow.comparison_methods import label
    for n, steps in cfg['scaling']:
        job = {'type': 'scaling', 'n_balls': n, 'methods': cfg['scaling_methods'], 'steps': steps,
               'consolidate_steps': cfg['scaling_consolidate_steps']}
        st, msg, res, el = drv.run(job, cfg['scaling_timeout'], 'scaling-%d' % n)
        res = res or {'balls': n, 'runs': []}
        done = len(res['runs'])
        for method in cfg['scaling_methods'][done:]:
            res['runs'].append({'method': method, 'label': label(method), 'status': st if st != 'ok' else 'missing',
                                'message': msg})
        for r in res['runs']:
            r.setdefault('status', 'ok')
        res['requested_balls'] = n
        results['scaling'].append(res)


def _map_cell(method, st, msg, res, elapsed, **coords):
    from msflow.comparison_methods import label
    cell = dict(coords, label=label(method), method=method, process_s=elapsed)
    if st != 'ok':
        cell.update(status=st, message=msg)
    else:
        rows = res.get('rows') or []
        cell.update(status=res['status'], message=res.get('message', ''), steps=res.get('steps'),
                    chosen_mode=res.get('chosen_mode'), chosen_every=res.get('chosen_every'),
                    max_abs_u=max((abs(r['u']) for r in rows), default=float('nan')),
                    final_u=rows[-1]['u'] if rows else float('nan'),
                    ns_per_ball_step=res.get('ns_per_ball_step'), lateral_error=res.get('lateral_error'),
                    wall_stiffness=res.get('wall_stiffness'), settings=res.get('settings'),
                    process=res.get('process'))
    return cell


def _slug(method):
    from msflow.comparison_methods import label
    return ''.join(c if c.isalnum() else '-' for c in label(method)).strip('-').lower()


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--quick', action='store_true', help='smoke mode: 1%% strain, loose only, tiny maps (< 5 min)')
    ap.add_argument('--out', help='directory receiving comparison.md and figures/comparison/ (default: doc/)')
    ap.add_argument('--work', help='directory for specimens, job files, logs and results.json '
                    '(default: /tmp/msflow-comparison-work-<mode>)')
    ap.add_argument('--yade', help='YADE executable for the worker processes (default: yade on PATH)')
    ap.add_argument('--strain', type=float, help='override the axial strain of the shear runs')
    ap.add_argument('--map-steps', dest='map_steps', type=int, help='override the DEM steps of a stability-map run')
    ap.add_argument('--jobs', type=int, help='worker processes at a time for the shear runs and the maps (default 2; '
                    'the scaling runs always run alone)')
    ap.add_argument('--lateral-friction', dest='lateral_friction', type=float,
                    help='friction of the four side walls during shear (default 0: a membrane; the platens keep 0.6)')
    ap.add_argument('--scenes', help="override the scenes, e.g. 'loose' or 'loose,dense'")
    ap.add_argument('--scaling', help="override the scaling sizes, e.g. '200:3000,2000:1000' (balls:steps)")
    ap.add_argument('--report-from', dest='report_from', metavar='RESULTS_JSON',
                    help='only rewrite the report from a results.json of an earlier run (in its work directory)')
    ap.add_argument('--worker', nargs=2, metavar=('JOB', 'RESULT'), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        worker(*args.worker)
        return None
    if args.report_from:
        with open(args.report_from) as f:
            results = json.load(f)
        results.setdefault('finished', os.path.getmtime(args.report_from))  # runs before 'finished' was kept
        out = os.path.abspath(args.out or os.path.join(REPO, 'doc'))
        print('compare_flowengine: wrote %s' % write_report(results, out))
        return results
    args.command = ' '.join(['yade -n -x scripts/compare_flowengine.py'] + list(argv))
    return drive(args)


if __name__ == '__main__':
    main(sys.argv[1:])
    sys.exit(0)
