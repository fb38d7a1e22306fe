"""The triaxial scripts as a user runs them (``yade -n -x scripts/triaxial_loose.py ...``), shortened to 2% axial
strain: the direction of the result (loose: pore pressure rises towards the confining pressure; dense: it falls
below its peak), Terzaghi's principle in the discrete model, what the run writes, the constant-volume emulation
and bad options."""
import csv
import json
import os
import subprocess

import numpy as np
import pytest

from msflow import triaxial_output, vtk_output

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = os.path.join(HERE, '..', '..', 'scripts')
CONFINING = 20e3


def run_script(state, out, *options):
    cmd = ['yade', '-n', '-x', os.path.join(SCRIPTS, 'triaxial_%s.py' % state), '--out', str(out)] + list(options)
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    return done


@pytest.fixture(scope='module')
def runs(tmp_path_factory):
    out = {}
    for state in ('loose', 'dense'):
        d = tmp_path_factory.mktemp(state)
        # seed 2: its specimens reach their e0 in the fewest preparation attempts (doc/specimens.md)
        done = run_script(state, d, '--seed', '2', '--strain', '0.02', '--vtk', '0.01', '--progress', '0.005')
        assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
        out[state] = (d, done.stdout)
    return out


def history(d):
    return triaxial_output.read_history(os.path.join(d, 'history.csv'))


def test_loose_pore_pressure_rises_towards_the_confining_pressure(runs):
    h = history(runs['loose'][0])
    u = h['pore_pressure']
    # a contractive skeleton in a closed cell: u builds up. The paper's loose specimen reaches 0.8 of the
    # confining pressure by 2 %; the direction check asks for more than a third of it, and for the rise to
    # hold (the last quarter of the run above its first quarter).
    assert u[-1] > CONFINING / 3
    n = len(u) // 4
    assert u[-n:].mean() > u[:n].mean()
    assert h['mean_effective_stress'][-1] < 0.75 * h['mean_effective_stress'][0]


def test_dense_pore_pressure_falls_below_its_peak(runs):
    h = history(runs['dense'][0])
    u = h['pore_pressure']
    assert u[-1] < u.max() - 0.1 * CONFINING
    assert u[-1] < 0
    assert h['mean_effective_stress'][-1] > h['mean_effective_stress'][0]


@pytest.mark.parametrize('state', ['loose', 'dense'])
def test_contacts_plus_pore_pressure_carry_the_wall_stress(runs, state):
    # Terzaghi's principle in the discrete model: the mean total stress from the walls (contacts with
    # friction, and pore forces) equals the contacts' Love-Weber stress plus u, within 10 % of the confinement.
    h = history(runs[state][0])
    assert np.abs(h['terzaghi_residual']).max() < 0.10
    recomputed = (h['boundary_mean_stress'] - h['mean_effective_stress'] - h['pore_pressure']) / CONFINING
    assert recomputed == pytest.approx(h['terzaghi_residual'], abs=1e-6)


@pytest.mark.parametrize('state', ['loose', 'dense'])
def test_a_run_writes_history_summary_figures_and_vtk(runs, state):
    d, stdout = runs[state]
    with open(os.path.join(d, 'history.csv')) as f:
        header = next(csv.reader(f))
    for column in ('axial_strain', 'deviator_stress', 'mean_total_stress', 'mean_effective_stress', 'pore_pressure',
                   'volumetric_strain', 'max_contact_force', 'coordination_number'):
        assert column in header
    h = history(d)
    # the first row is one DEM step into the shear (a loaded scene needs one step to have its forces):
    # v dt / H = 0.01 x 2.3e-6 / 0.1 = 2.3e-7
    assert h['axial_strain'][0] == pytest.approx(0.0, abs=1e-6)
    assert h['axial_strain'][-1] >= 0.02
    assert np.all(np.diff(h['axial_strain']) > 0)
    with open(os.path.join(d, 'summary.json')) as f:
        s = json.load(f)
    assert s['state'] == state and s['mode'] == 'coupled' and s['engine_mode'] == 'coupled'
    assert s['engine_every'] >= 1 and s['dem_steps'] > 0 and s['n_balls'] > 100
    assert s['final']['pore_pressure'] == pytest.approx(h['pore_pressure'][-1], rel=1e-6)
    for name in ('stress_path', 'pore_pressure', 'deviator', 'terzaghi', 'contact_network'):
        path = os.path.join(d, name + '.png')
        assert os.path.getsize(path) > 10000
        with open(path, 'rb') as f:
            assert f.read(8) == b'\x89PNG\r\n\x1a\n'
    pos, fields = vtk_output.read_balls(os.path.join(d, 'vtk', 'balls_final.vtk'))
    assert len(pos) == s['n_balls']
    # the mean of the balls' pressures in the VTK file is the engine's mean pressure of the last row
    assert fields['pore_pressure'].mean() == pytest.approx(s['final']['pore_pressure'], rel=1e-6, abs=1e-6)
    assert len(s['vtk_files']) >= 3
    assert 'axial strain' in stdout and 'left ~' in stdout  # progress on the terminal


def test_constant_volume_keeps_the_volume_and_reports_the_equivalent_pore_pressure(runs, tmp_path):
    specimen = os.path.join(runs['loose'][0], 'specimen.yade.gz')
    done = run_script('loose', tmp_path, '--specimen', specimen, '--mode', 'constant-volume', '--strain', '0.01',
                      '--vtk', '0', '--no-plots')
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    h = history(tmp_path)
    assert np.abs(h['volumetric_strain']).max() < 1e-4
    # u_eq = confining - lateral wall stress, and total = effective + u_eq by construction
    assert h['lateral_total_stress'] == pytest.approx(np.full(len(h['pore_pressure']), CONFINING), rel=1e-9)
    assert h['pore_pressure'][-1] > 0  # the loose skeleton wants to contract: held at constant volume it unloads


def session(out, commands, *options):
    """``yade scripts/triaxial_loose.py`` without ``-x``, as a user starts it, with *commands* typed at the prompt
    that follows the script (YADE's IPython prompt reads a pipe as it reads a terminal)."""
    cmd = ['yade', '-n', os.path.join(SCRIPTS, 'triaxial_loose.py'), '--out', str(out), '--no-plots', '--vtk', '0',
           '--strain', '0.003'] + list(options)
    done = subprocess.run(cmd, input='\n'.join(commands + ['exit()']) + '\n', capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    said = {}
    for line in done.stdout.splitlines():
        if 'SAID ' in line:  # the prompt's echo can precede it on the same line
            name, value = line.split('SAID ', 1)[1].split(' ', 1)
            said[name] = json.loads(value)
    return done.stdout, said


def test_a_session_without_x_leaves_the_scene_alive_at_the_prompt(runs, tmp_path):
    specimen = os.path.join(runs['loose'][0], 'specimen.yade.gz')
    stdout, said = session(tmp_path, [
        "import json",
        "print('SAID u', json.dumps(fluid.meanPressure()))",
        "print('SAID rows', json.dumps([len(run.history.rows), len(plot.data['u'])]))",
        "print('SAID plot_u', json.dumps(plot.data['u'][-1]))",
        "print('SAID running', json.dumps(O.running))",
        "O.engines = O.engines + [PyRunner(command='pass', iterPeriod=1, label='mine')]; O.run(20, True)",
        "print('SAID mine', json.dumps(any(e.label == 'mine' for e in O.engines)))",
    ], '--specimen', specimen)
    h = history(tmp_path)
    with open(tmp_path / 'summary.json') as f:
        final = json.load(f)['final']
    assert 'fluid.meanPressure()' in stdout and 'plot.plot()' in stdout  # what to type next
    assert said['running'] is False  # paused at the goal, not exited
    assert said['u'] == final['pore_pressure'] and said['u'] > 0  # the engine, by its label, as the test ended
    assert said['rows'] == [len(h['pore_pressure'])] * 2  # yade.plot was fed every history row
    assert said['plot_u'] == pytest.approx(h['pore_pressure'][-1] / 1e3, rel=1e-6)  # in kPa
    assert said['mine'] is True  # the user's own engines stay in the scene


def test_interactive_builds_the_scene_paused_and_o_run_runs_the_test(runs, tmp_path):
    specimen = os.path.join(runs['loose'][0], 'specimen.yade.gz')
    stdout, said = session(tmp_path, [
        "import json, os",
        "print('SAID start', json.dumps([len(run.history.rows), O.running, os.path.exists(%r)]))"
        % str(tmp_path / 'summary.json'),
        "O.run(); O.wait()",
        "print('SAID end', json.dumps([run.done, run.summary['final']['axial_strain']]))",
    ], '--specimen', specimen, '--interactive')
    assert 'O.run()' in stdout
    assert said['start'] == [1, False, False]  # built, first row recorded, waiting for the user
    assert said['end'][0] is True and said['end'][1] >= 0.003
    assert os.path.exists(tmp_path / 'summary.json') and len(history(tmp_path)['pore_pressure']) >= 3
    assert run_script('loose', tmp_path, '--interactive').returncode == 2  # with -x it has no prompt to leave


def _cycle(tmp, csr, *options):
    out = tmp / ('csr%g' % csr)
    done = subprocess.run(['yade', '-n', '-x', os.path.join(SCRIPTS, 'cyclic_triaxial.py'), '--quick', '--state', 'medium',
                           '--csr', str(csr), '--frequency', '10', '--out', str(out)] + list(options),
                          capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    with open(out / 'summary.json') as f:
        s = json.load(f)
    with open(out / 'cycles.csv') as f:
        return out, s, list(csv.DictReader(f))


def test_one_cycle_of_cyclic_loading_builds_pore_pressure_with_the_load(tmp_path):
    # scripts/cyclic_triaxial.py --quick (a smoke test of msflow.cyclic): one load cycle on the medium specimen at
    # CSR 0.35 and, from the specimen it settled, at 0.1. The skeleton closed in the cell turns the larger cycle
    # into more pore pressure (the direction check: in doc/cyclic.md the medium seeds liquefy within 4-10 cycles at
    # 0.35 and not within 100 at 0.1); the small load the specimen carries, so the platen follows it. (The loose
    # specimen would not do here: its r_u creeps to about 0.2 in the first cycle at any CSR.)
    out, big, big_cycles = _cycle(tmp_path, 0.35)
    assert big['resettled']['converged'] and big['cycles_run'] >= 1.0 - 1e-6
    assert big['q_cyc'] == pytest.approx(0.35 * 2 * CONFINING)
    assert all(os.path.exists(out / name) for name in ('butterfly.png', 'loops.png', 'cycles.png', 'history.csv'))
    _, small, small_cycles = _cycle(tmp_path, 0.1, '--specimen', str(out / 'specimen_settled.yade.gz'))
    assert small['resettled']['steps'] <= 5000  # it was saved at rest
    assert small['q_amplitude_achieved'] == pytest.approx(small['q_cyc'], rel=0.15)
    ru_big, ru_small = float(big_cycles[0]['ru_max']), float(small_cycles[0]['ru_max'])
    assert ru_big > 0.02 and ru_big > 5 * ru_small
    bad = subprocess.run(['yade', '-n', '-x', os.path.join(SCRIPTS, 'cyclic_triaxial.py'), '--csr', '0.5'],
                         capture_output=True, text=True, timeout=300)
    assert bad.returncode != 0 and '--csr' in bad.stderr


def test_a_quick_resistance_campaign_and_its_report(tmp_path):
    # scripts/cyclic_resistance.py --quick (2 levels, 1 seed, 1 cycle, fluid, constant volume and auto, and one run
    # at another frequency) and scripts/cyclic_report.py on its folder: every run is there, loaded from the specimen
    # the first one settled, and the document has each mode's table (auto's with what it ran in), the rate table
    # and the targets
    out = tmp_path / 'medium'
    done = subprocess.run(['/usr/bin/python3', os.path.join(SCRIPTS, 'cyclic_resistance.py'), '--state', 'medium',
                           '--quick', '--frequencies', '20', '--modes', 'coupled,constant-volume,auto', '--out', str(out)],
                          capture_output=True, text=True,
                          timeout=1200)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    with open(out / 'resistance.json') as f:
        r = json.load(f)
    assert len(r['rows']) == 6 and all(x['status'] == 'ok' for x in r['rows'])
    assert [x['frequency'] for x in r['frequency_study']] == [20.0]
    for x in r['rows']:
        with open(out / 'runs' / ('%s_csr%g_seed1' % (x['mode'], x['csr'])) / 'summary.json') as f:
            s = json.load(f)
        if x['mode'] == 'coupled' and x['csr'] == max(r['levels']):
            assert s['resettled']['converged']  # it prepared and settled the specimen
        else:
            assert s['resettled']['steps'] <= 5000  # it loaded the settled one
    doc = tmp_path / 'cyclic.md'
    done = subprocess.run(['/usr/bin/python3', os.path.join(SCRIPTS, 'cyclic_report.py'), str(out), '--out', str(doc)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    text = doc.read_text()
    for part in ('## medium', '### coupled', '### constant-volume', '### Loading rate', '### Targets (coupled)'):
        assert part in text
    picks = [json.load(open(out / 'runs' / ('auto_csr%g_seed1' % c) / 'summary.json'))['engine_mode'] for c in r['levels']]
    assert '### auto, ' in text and all(m in text for m in picks) and '2 runs' in text
    assert os.path.getsize(tmp_path / 'figures' / 'cyclic' / 'cyclic_medium_resistance.png') > 10000
    # a page of other campaigns (another fluid): its own title, findings and figure names, beside the first page's
    findings, other = tmp_path / 'findings.md', tmp_path / 'other.md'
    findings.write_text('## What these campaigns say\n\nA hand-written line.\n')
    done = subprocess.run(['/usr/bin/python3', os.path.join(SCRIPTS, 'cyclic_report.py'), str(out), '--out', str(other),
                           '--findings', str(findings), '--figures', 'cyclic_water', '--title', 'At water'],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    text = other.read_text()
    assert text.startswith('# At water\n') and 'A hand-written line.' in text and 'figures/cyclic/cyclic_water_medium_' in text
    assert 'figures/cyclic/cyclic_medium_' not in text
    assert os.path.getsize(tmp_path / 'figures' / 'cyclic' / 'cyclic_water_medium_resistance.png') > 10000


def test_a_rate_study_runs_each_engine_variant_at_each_frequency_on_one_specimen(tmp_path):
    # scripts/cyclic_rate_study.py, half a cycle at two frequencies and a short hold, for the campaigns' engine and
    # one with --engine relativeDrag=True: the first run settles the specimen, every other loads it, each variant's
    # attributes reach its runs' engines, and the page has both tables
    out, doc = tmp_path / 'rate', tmp_path / 'rate.md'
    done = subprocess.run(['/usr/bin/python3', os.path.join(SCRIPTS, 'cyclic_rate_study.py'), '--state', 'medium',
                           '--csr', '0.35', '--frequencies', '20,40', '--max-cycles', '0.5', '--hold', '0.05',
                           '--variant', 'paper:', '--variant', 'drag:relativeDrag=True,dragPermeability=1e-4',
                           '--out', str(out), '--doc', str(doc)], capture_output=True, text=True, timeout=1200)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    with open(out / 'rate.json') as f:
        r = json.load(f)
    assert sorted((x['variant'], x['csr'], x['frequency']) for x in r['rows']) == sorted(
        (v, c, f) for v in ('paper', 'drag') for c, f in ((0.35, 20.0), (0.35, 40.0), (0.002, 10.0)))
    assert all(x['status'] == 'ok' for x in r['rows'])
    for x in r['rows']:
        assert x['engine_extra'] == ({} if x['variant'] == 'paper' else {'relativeDrag': True, 'dragPermeability': 1e-4})
        assert x['e0_cell'] == pytest.approx(r['rows'][0]['e0_cell'], abs=1e-12)  # one specimen
    text = doc.read_text()
    assert 'dragPermeability=0.0001, relativeDrag=True' in text and 'r_u per second' in text
    # half a cycle has no whole cycle to judge the platen by: said so, not warned about as a platen that lagged
    logs = [p.read_text() for p in out.glob('**/run.log')]
    assert len(logs) == 6 and all('q amplitude not measured (no whole cycle)' in t for t in logs)
    assert not any('WARNING: the deviator' in t for t in logs)
    bad = subprocess.run(['/usr/bin/python3', os.path.join(SCRIPTS, 'cyclic_rate_study.py'), '--variant', 'x:relativDrag=1',
                          '--out', str(tmp_path / 'bad')], capture_output=True, text=True, timeout=300)
    assert bad.returncode != 0 and 'relativDrag' in bad.stderr


def test_a_deviator_that_follows_the_load_has_the_load_amplitude_in_either_shape():
    # msflow.cyclic's achieved deviator: the first harmonic of 40 rows a cycle over the load shape's own, so that
    # a platen that follows a triangle exactly reads 1 (its raw first harmonic is 8 / pi^2 = 0.81); with a lag of
    # 0.05 cycles and a 0.3 drift added, the amplitude stays and the lag is read back
    from msflow import cyclic, resistance
    phases = np.arange(40 * 3) / 40.0
    for shape in ('sine', 'triangle'):
        c = cyclic.Cycles(CONFINING, 0.01, 2650.0, resistance.SHAPE_HARMONIC[shape])
        for k, ph in enumerate(phases):
            q = 4000.0 * cyclic.wave(shape, ph - 0.05) + 0.3 * 4000.0 * ph
            c.add({'deviator_stress': q, 'pore_pressure': 0.0, 'axial_strain': 0.0, 'mean_effective_stress': CONFINING,
                   'time': ph}, ph)
        rows = c.all()
        assert len(rows) == 3
        # the report's reading of the same history (scripts/cyclic_report.py, from history.csv)
        again = resistance.cycle_amplitudes(phases, [4000.0 * cyclic.wave(shape, ph - 0.05) + 1200.0 * ph
                                                     for ph in phases], resistance.SHAPE_HARMONIC[shape])
        assert [a['q_amplitude'] for a in again[:2]] == pytest.approx([r['q_amplitude'] for r in rows[:2]])
        for r in rows:
            assert r['q_amplitude'] == pytest.approx(4000.0, rel=0.05)
            if shape == 'sine':
                assert r['q_lag'] == pytest.approx(0.05, abs=0.005)


def test_bad_options_stop_with_a_message_naming_them(tmp_path):
    for option, value in (('--strain', '-0.1'), ('--fluid-modulus', 'nan'), ('--lateral-friction', '-1')):
        done = run_script('loose', tmp_path, option, value)
        assert done.returncode != 0
        assert option in done.stderr


def test_the_batch_table_runs_under_yade_batch(tmp_path):
    from yade.utils import TableParamReader
    lines = TableParamReader(os.path.join(SCRIPTS, 'triaxial_batch.table')).paramDict()
    assert len(lines) >= 6
    for params in lines.values():
        assert eval(params['state']) in ('loose', 'dense')
        assert float(eval(params['fluid_modulus'])) > 0 and float(eval(params['permeability'])) >= 0
    # one short job through yade-batch itself, as a user would run the table
    table = tmp_path / 'one.table'
    table.write_text("!SCRIPT description state seed strain cell\n"
                     "%s quick 'loose' 1 0.002 'box'\n" % os.path.join(SCRIPTS, 'triaxial_batch.py'))
    env = dict(os.environ, MSFLOW_BATCH_OUT=str(tmp_path / 'out'))
    done = subprocess.run(['yade-batch', '-j', '1', '--disable-pynotify', '--log', str(tmp_path / 'job.@.log'),
                           str(table)], cwd=str(tmp_path), env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    with open(tmp_path / 'out' / 'quick' / 'summary.json') as f:
        s = json.load(f)
    assert s['cell'] == 'box' and s['final']['axial_strain'] >= 0.002


def test_loose_and_dense_go_on_one_set_of_axes(runs, tmp_path):
    done = subprocess.run(['/usr/bin/python3', os.path.join(SCRIPTS, 'plot_loose_dense.py'), '--loose',
                           str(runs['loose'][0]), '--dense', str(runs['dense'][0]), '--out', str(tmp_path)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    for name in ('stress_path', 'pore_pressure', 'deviator'):
        assert os.path.getsize(tmp_path / ('loose_dense_%s.png' % name)) > 10000
