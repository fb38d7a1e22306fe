"""Smoke test of scripts/analytic_suite.py --quick: every case runs with both engines, every error is finite,
and the document rendered from results.json (--report-only) is the one the run wrote. The accuracy figures
themselves are the full run's (doc/accuracy.md), not a timed test's."""
import json
import math
import os
import re
import shutil
import subprocess

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(REPO, 'scripts', 'analytic_suite.py')


def _suite(*args):
    yade = shutil.which('yade') or 'yade'
    env = dict(os.environ, OMP_NUM_THREADS='1')
    proc = subprocess.run([yade, '-n', '-x', SCRIPT] + list(args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          stdin=subprocess.DEVNULL, env=env, timeout=900)
    log = proc.stdout.decode(errors='replace')
    assert proc.returncode == 0, log[-3000:]
    return log


@pytest.fixture(scope='module')
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp('accuracy')
    _suite('--quick', '--perturb', '--out', str(out), '--doc', str(out / 'accuracy.md'), '--cache', str(out / 'column'))
    with open(out / 'results.json') as f:
        return out, json.load(f)


def test_both_cases_ran_every_method_with_finite_errors(quick):
    _, results = quick
    skempton = results['cases']['skempton']
    assert {r['method'] for r in skempton['rows']} >= {'msflow lumped', 'msflow auto', 'msflow coupled every=1',
                                                       'FlowEngine default', 'FlowEngine finest'}
    assert all(math.isfinite(r['B']) and math.isfinite(r['error']) and r['ns'] > 0 for r in skempton['rows'])
    terzaghi = results['cases']['terzaghi']
    methods = {r['method'] for r in terzaghi['rows']}
    assert methods >= {'msflow auto', 'msflow coupled every=1', 'msflow coupled every=5', 'FlowEngine default',
                       'FlowEngine finest'}
    for r in terzaghi['rows']:
        assert not r['failed'], (r['method'], r['failed'])
        assert all(math.isfinite(r['errors'][k]) for k in ('U_mean', 'U_settlement', 'oscillation')), r['method']
    assert any(r['perturbed'] for r in terzaghi['rows']) and any(r['perturbed'] for r in skempton['rows'])
    seepage = results['cases']['seepage']
    assert {r['method'] for r in seepage['rows']} >= {'msflow auto', 'msflow coupled every=1', 'FlowEngine default'}
    assert all(math.isfinite(r['error']) and math.isfinite(r['steady']) for r in seepage['rows'])
    sweep = results['cases']['sweep']
    assert {r['method'] for r in sweep['rows']} == {'undrained reference', 'dry', 'msflow coupled every=1',
                                                    'msflow auto'}
    assert all(r['status'] == 'stable' and math.isfinite(r['u']) for r in sweep['rows'])
    mandel = results['cases']['mandel']
    assert {r['method'] for r in mandel['rows']} >= {'msflow auto', 'msflow coupled every=1', 'FlowEngine default'}
    assert all(math.isfinite(r['errors']['exact_ratio']) for r in mandel['rows'])
    fe = [r for r in mandel['rows'] if r['method'].startswith('FlowEngine')]
    assert all(not r['failed'] and math.isfinite(r['error']) for r in fe)


def test_the_ensemble_runs_replicas_that_differ_only_by_the_jitter(quick):
    _, results = quick
    rows = results['cases']['ensemble']['rows']
    assert {r['method'] for r in rows} == {'msflow auto', 'FlowEngine default', 'constant volume', 'dry drained'}
    assert all(r['status'] == 'stable' and len(r['curve']) > 2 for r in rows)
    auto = sorted((r for r in rows if r['method'] == 'msflow auto'), key=lambda r: r['replica'])
    assert [r['replica'] for r in auto] == [1, 2]
    assert auto[0]['curve'][0] == pytest.approx(auto[1]['curve'][0], rel=1e-6)  # the same specimen
    assert auto[0]['curve'][-1][1] != auto[1]['curve'][-1][1]  # and another trajectory


def test_the_document_from_results_json_is_the_document_of_the_run(quick, tmp_path):
    out, _ = quick
    written = (out / 'accuracy.md').read_text()
    assert '## Skempton' in written and "## Terzaghi" in written and 'Round-off check' in written
    assert '## Seepage' in written and '## Drainage sweep' in written and '## Mandel-Cryer' in written
    assert '## Error against cost' in written and '## Shear ensembles' in written
    _suite('--report-only', '--out', str(out), '--doc', str(tmp_path / 'again.md'), '--figures', str(tmp_path))
    again = (tmp_path / 'again.md').read_text()
    rendered = re.compile(r", rendered from the runs' results by `[^`]*`")
    assert rendered.search(again), 'the rendered document names its command'
    assert rendered.sub('', again) == written
    for figure in ('accuracy_terzaghi.png', 'accuracy_seepage.png', 'accuracy_sweep.png', 'accuracy_mandel.png',
                   'accuracy_vs_cost.png', 'accuracy_ensemble.png'):
        assert (tmp_path / figure).stat().st_size > 0
