"""Make the loose and dense specimens of the reference paper in both cells, for seeds 1..3.

Run headless with YADE::

    yade -n -x scripts/make_specimens.py [--out DIR] [--seeds 1,2,3] [--cells cylinder,box]
                                         [--states loose,dense] [--e-tolerance 0.02|none]
                                         [--max-attempts 4] [--json FILE]
    /usr/bin/python3 scripts/specimens_report.py FILE [FILE ...]   # doc/specimens.md's measured section

Prints, per specimen, the void ratio over the whole cell and over the inner region (more than one
ball diameter from every wall), the ball count, the wall stresses and the preparation time; then
mean and spread per cell and state.  Each specimen is targeted at its protocol's e0 (see
:func:`msflow.specimen.prepare`): the attempts (compaction friction -> e0_cell) are printed too.  With ``--out`` each specimen is saved with ``O.save`` as
``DIR/<state>_<cell>_seed<k>.yade.gz`` (reload it with :func:`msflow.specimen.load`).  With ``--json`` every
specimen's figures, attempts and times go to FILE, with the run's provenance, for scripts/specimens_report.py.
"""
import argparse
import json
import os
import sys
import time

import numpy as np

from yade import O

from msflow import provenance, specimen

# Under ``yade -x`` __file__ is /usr/bin/yade (YADE execs the script in its own globals): the code object knows.
REPO = os.path.dirname(os.path.dirname(os.path.abspath((lambda: None).__code__.co_filename)))

ap = argparse.ArgumentParser()
ap.add_argument('--out', default=None)
ap.add_argument('--seeds', default='1,2,3')
ap.add_argument('--cells', default='cylinder,box')
ap.add_argument('--states', default='loose,dense')
ap.add_argument('--e-tolerance', default=None,
                help="tolerance on e0_cell of the targeting (default: the library's, 0.02); 'none' disables it")
ap.add_argument('--max-attempts', type=int, default=None)
ap.add_argument('--saved', default=None, metavar='DIR',
                help='report the specimens saved by scripts/validate_triaxial.py in DIR (DIR/<state>_seed<k>/'
                     'specimen.yade.gz, with the record of their preparation) instead of preparing them again; '
                     '--cells is then theirs')
ap.add_argument('--json', default=None, help='write every specimen\'s figures and the provenance to this file')
args = ap.parse_args(sys.argv[1:])
header = provenance.header(REPO, ['yade', '-n', '-x', 'scripts/make_specimens.py'] + sys.argv[1:])
t_start = time.time()
records = []

kw = {}
if args.e_tolerance is not None:
    kw['e_tolerance'] = None if args.e_tolerance.lower() == 'none' else float(args.e_tolerance)
if args.max_attempts is not None:
    kw['max_attempts'] = args.max_attempts

rows = []
for state in args.states.split(','):
    for cell in (args.cells.split(',') if not args.saved else [None]):
        for seed in [int(s) for s in args.seeds.split(',')]:
            if args.saved:
                sp = specimen.load(os.path.join(args.saved, '%s_seed%d' % (state, seed), 'specimen.yade.gz'))
                cell = sp.cell.kind
                O.run(1, True)  # a loaded scene has no forces until it steps: the wall stresses need them
            else:
                sp = specimen.prepare(cell, state, seed, **kw)
            st = sp.cell.wall_stresses()
            t = sp.timings
            print('%-5s %-8s seed %d  n %3d  e0_cell %.3f  e0_inner %.3f  axial %.0f lateral %.0f Pa'
                  '  steps %d+%d  %.1f s%s' % (state, cell, seed, sp.n_balls, sp.e0_cell,
                                               sp.e0_inner, st['axial'], st['lateral'],
                                               t['compaction_steps'], t['settle_steps'],
                                               t['total_s'], '' if getattr(sp, 'converged', True) else ' NOT CONVERGED'),
                  flush=True)
            tg = sp.params.get('targeting')
            if tg:
                print('      attempts: %s; kept %d (%s); %s; all attempts %.1f s'
                      % (', '.join('mu %.4g%s -> %.3f' % (a['value'], '' if a['compaction_rate'] == sp.params['targeting']['attempts'][0]['compaction_rate'] else ' rate %.3g' % a['compaction_rate'], a['e0_cell']) for a in tg['attempts']),
                         tg['chosen'], 'within tolerance' if tg['within_tolerance'] else 'OUT OF TOLERANCE',
                         tg['stop_reason'], t['targeting_s']), flush=True)
            rows.append((state, cell, sp.e0_cell, sp.e0_inner, t.get('targeting_s', t['total_s'])))
            records.append(dict(state=state, cell=cell, seed=seed, n_balls=sp.n_balls, e0_cell=sp.e0_cell,
                                e0_inner=sp.e0_inner, e_target=sp.params['e_target'], converged=getattr(sp, 'converged', None),
                                time_s=t.get('targeting_s', t['total_s']), targeting=tg))
            if args.out:
                os.makedirs(args.out, exist_ok=True)
                specimen.save(sp, os.path.join(args.out, '%s_%s_seed%d.yade.gz' % (state, cell, seed)))

print('\nstate cell      e0_cell mean (min..max)   e0_inner mean (min..max)   time mean [s] (all attempts)')
for state in args.states.split(','):
    for cell in sorted({x[1] for x in rows if x[0] == state}):
        r = np.array([x[2:] for x in rows if x[0] == state and x[1] == cell])
        print('%-5s %-8s  %.3f (%.3f..%.3f)      %.3f (%.3f..%.3f)        %.1f'
              % (state, cell, r[:, 0].mean(), r[:, 0].min(), r[:, 0].max(), r[:, 1].mean(),
                 r[:, 1].min(), r[:, 1].max(), r[:, 2].mean()))
if args.json:
    with open(args.json, 'w') as f:
        source = None
        if args.saved and os.path.exists(os.path.join(args.saved, 'run_info.json')):
            with open(os.path.join(args.saved, 'run_info.json')) as g:
                source = json.load(g)['header']  # the run that prepared them
        json.dump(dict(header=header, source=source, wall_time_s=time.time() - t_start, specimens=records), f,
                  indent=1)
