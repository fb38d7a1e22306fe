"""Smoke test of scripts/compare_flowengine.py --quick: one command writes the report, its figures and CSVs, and the
numbers in them are finite (the full comparison is run by hand; see doc/comparison.md).  The report itself
(scripts/comparison, outside the installed package) must not change the results it is given, so that the
report rewritten from results.json is the one the run wrote."""
import csv
import json
import math
import os
import shutil
import subprocess
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(REPO, 'scripts', 'compare_flowengine.py')
sys.path.insert(0, os.path.join(REPO, 'scripts'))


@pytest.fixture(scope='module')
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp('comparison')
    yade = shutil.which('yade') or 'yade'
    env = dict(os.environ, OMP_NUM_THREADS='1')
    proc = subprocess.run([yade, '-n', '-x', SCRIPT, '--quick', '--out', str(out), '--work', str(out / 'work')],
                          stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, env=env, timeout=600)
    log = proc.stdout.decode(errors='replace')
    assert proc.returncode == 0, log[-3000:]
    return out, log


def _rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def _finite(value):
    return value not in ('', None) and math.isfinite(float(value))


def test_quick_writes_the_report_figures_and_csvs(quick):
    out, log = quick
    md = (out / 'comparison.md').read_text()
    for heading in ('## Speed against accuracy', '## Stability maps', '## Scaling', '## Targets', '## Verdict'):
        assert heading in md
    figdir = out / 'figures' / 'comparison'
    for name in ('curves_loose.png', 'speed_accuracy.png', 'stability_msflow.png', 'stability_flowengine.png',
                 'scaling.png', 'shear_runs.csv', 'shear_curves.csv', 'stability.csv', 'scaling.csv'):
        assert (figdir / name).stat().st_size > 0, name
    assert '--quick' in md


def test_quick_shear_runs_are_finite_and_the_references_compare(quick):
    out, _ = quick
    rows = {r['method']: r for r in _rows(out / 'figures' / 'comparison' / 'shear_runs.csv')}
    for name in ('dry drained', 'constant volume', 'msflow auto', 'msflow coupled, every 1', 'FlowEngine default',
                 'FlowEngine finest'):
        r = rows[name]
        assert r['status'] == 'stable', (name, r['message'])
        assert float(r['final_axial_strain']) > 0.009, name
        for key in ('ns_per_ball_step', 'final_u_Pa', 'final_p_eff_Pa', 'd_msflow_ref', 'd_flowengine_ref'):
            assert _finite(r[key]), (name, key, r[key])
    assert float(rows['msflow coupled, every 1']['d_msflow_ref']) == 0.0
    assert float(rows['FlowEngine finest']['d_flowengine_ref']) == 0.0
    assert rows['msflow auto']['chosen_mode'] in ('lumped', 'coupled', 'undrained')
    curves = _rows(out / 'figures' / 'comparison' / 'shear_curves.csv')
    assert curves and all(_finite(c['u']) and _finite(c['p_eff']) for c in curves)


def test_quick_maps_and_scaling_have_every_cell(quick):
    out, _ = quick
    cells = _rows(out / 'figures' / 'comparison' / 'stability.csv')
    assert len(cells) >= 6
    assert all(c['status'] in ('stable', 'diverged', 'error', 'crashed', 'timeout') for c in cells)
    scaling = _rows(out / 'figures' / 'comparison' / 'scaling.csv')
    measured = [s for s in scaling if s['status'] == 'ok']
    assert {s['method'] for s in measured} >= {'dry drained', 'msflow auto'}
    assert all(_finite(s['ns_per_ball_step']) and float(s['ns_per_ball_step']) > 0 for s in measured)


def test_the_report_from_results_json_is_the_report_of_the_run(quick, tmp_path):
    from comparison import report
    from comparison.lookup import COUPLED_EVERY_1, FLOWENGINE_FINEST
    out, _ = quick
    with open(out / 'work' / 'results.json') as f:
        results = json.load(f)
    before = json.dumps(results)
    for n in (1, 2):  # twice from the same dict: the first report must leave nothing behind that the second reads
        path = report.write(results, str(tmp_path / str(n)), COUPLED_EVERY_1, FLOWENGINE_FINEST)
        assert json.dumps(results) == before, 'the report changed its input'
        with open(path) as f:
            assert f.read() == (out / 'comparison.md').read_text(), n
