"""Wall time of the full triaxial tests, with the fluid engine and without it, one run at a time.

    /usr/bin/python3 scripts/benchmark_triaxial.py [--strain 0.2] [--out results/benchmark_triaxial]
                                                   [--modes coupled,dry,constant-volume]

For loose and dense (seed 1, cylindrical cell) it prepares the specimen once, then shears that same
specimen with each mode (``coupled``: the full method as the scripts run it; ``dry``: no fluid engine,
lateral stress held; ``constant-volume``: no fluid engine, the dry emulation of an undrained test) and
prints the shear wall times and their ratio to the dry run. Runs are sequential so that they do not
share the cores.
"""
import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def run(state, out, options):
    os.makedirs(out, exist_ok=True)
    cmd = ['yade', '-n', '-x', os.path.join(HERE, 'triaxial_%s.py' % state), '--out', out, '--vtk', '0',
           '--no-plots', '--progress', '0.05'] + options
    t0 = time.time()
    with open(os.path.join(out, 'log.txt'), 'w') as log:
        rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT)
    if rc:
        sys.exit('benchmark_triaxial: %s failed, see %s/log.txt' % (' '.join(cmd), out))
    with open(os.path.join(out, 'summary.json')) as f:
        s = json.load(f)
    s['process_s'] = time.time() - t0
    return s


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--strain', default='0.2')
    ap.add_argument('--out', default=os.path.join('results', 'benchmark_triaxial'))
    ap.add_argument('--modes', default='coupled,dry,constant-volume')
    args = ap.parse_args()
    modes = args.modes.split(',')
    print('state  mode              balls   DEM steps   shear [s]   us/ball-step   x dry   preparation [s]')
    for state in ('loose', 'dense'):
        prep = run(state, os.path.join(args.out, state + '_prepare'), ['--strain', '0.0001', '--mode', 'dry'])
        specimen = os.path.join(args.out, state + '_prepare', 'specimen.yade.gz')
        results = {m: run(state, os.path.join(args.out, '%s_%s' % (state, m)),
                          ['--specimen', specimen, '--mode', m, '--strain', args.strain]) for m in modes}
        dry = results.get('dry', {}).get('wall_time_shear_s')
        for m, s in results.items():
            print('%-6s %-16s %6d %11d %11.1f %14.3f %7s %17.0f' % (
                state, m + (' (every %s)' % s['engine_every'] if 'engine_every' in s else ''), s['n_balls'],
                s['dem_steps'], s['wall_time_shear_s'], s['us_per_ball_step'],
                '%.2f' % (s['wall_time_shear_s'] / dry) if dry else '-', prep['wall_time_preparation_s']), flush=True)


if __name__ == '__main__':
    main()
