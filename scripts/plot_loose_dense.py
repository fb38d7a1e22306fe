"""Loose and dense on the same axes, as the reference paper draws them (its Figs. 5 and 6).

    python3 scripts/plot_loose_dense.py [--loose results/loose] [--dense results/dense] [--out results]

Reads the history.csv of two runs of scripts/triaxial_loose.py and triaxial_dense.py and writes
loose_dense_stress_path.png, loose_dense_pore_pressure.png and loose_dense_deviator.png.
"""
import argparse
import json
import os
import sys

from msflow import triaxial_output as output
from msflow import triaxial_plots as plots

ap = argparse.ArgumentParser()
ap.add_argument('--loose', default='results/loose')
ap.add_argument('--dense', default='results/dense')
ap.add_argument('--out', default='results')
args = ap.parse_args()
runs = []
for state, d in (('loose', args.loose), ('dense', args.dense)):
    path = os.path.join(d, 'history.csv')
    if not os.path.exists(path):
        sys.exit('plot_loose_dense: %s not found; run yade -n -x scripts/triaxial_%s.py first' % (path, state))
    with open(os.path.join(d, 'summary.json')) as f:
        s = json.load(f)
    runs.append(('%s, e0 = %.2f' % (state, s['e0_cell']), output.read_history(path)))
    confining = s['confining_stress']
os.makedirs(args.out, exist_ok=True)
plots.stress_path(runs, os.path.join(args.out, 'loose_dense_stress_path.png'), title='Effective stress paths')
plots.pore_pressure(runs, os.path.join(args.out, 'loose_dense_pore_pressure.png'), confining=confining)
plots.deviator(runs, os.path.join(args.out, 'loose_dense_deviator.png'))
print('plot_loose_dense: figures in %s' % args.out)
