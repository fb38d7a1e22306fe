"""The sections of doc/validation.md, from what the runs of ``scripts/validate_triaxial.py`` wrote.

Each section is a function of the results folder (and the seeds, strains and figure folder) that writes its
part of the document; :func:`report` writes them in order. The runs' settings that the sections read are
here too (:data:`SENSITIVITY`, :data:`CONFINING`), so that the runner and the report cannot disagree.
"""
import json
import os

import numpy as np

import dense_gap
from msflow import triaxial_output as output
from msflow import triaxial_plots as plots
from msflow.paper import PAPER_FLUID_MODULUS

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EW = PAPER_FLUID_MODULUS
CONFINING = 20e3

#: The sensitivity runs of section "Code or machine?": (name, state, script options, YADE options, what changed).
SENSITIVITY = [('dense_repeat', 'dense', [], [], 'nothing: the saved specimen sheared again'),
               ('dense_Ew_1e-6', 'dense', ['--fluid-modulus', repr(EW * (1 + 1e-6))], [], 'Ew x (1 + 1e-6)'),
               ('dense_yade_j2', 'dense', [], ['-j', '2'], "YADE's -j 2 (two OpenMP threads; the core's overlap "
                                                            "then stops, so its summation order changes too)"),
               ('loose_Ew_1e-6', 'loose', ['--fluid-modulus', repr(EW * (1 + 1e-6))], [], 'Ew x (1 + 1e-6)')]


def load(out, name):
    d = os.path.join(out, name)
    if not os.path.exists(os.path.join(d, 'summary.json')):
        return None
    with open(os.path.join(d, 'summary.json')) as f:
        s = json.load(f)
    return s, output.read_history(os.path.join(d, 'history.csv'))


def metrics(s, h):
    ea, u = h['axial_strain'], h['pore_pressure']
    after = ea >= 0.02
    return {'e0_cell': s['e0_cell'], 'e0_inner': s['e0_inner'], 'n_balls': s['n_balls'],
            'u_2pct': output.value_at(h, 0.02, 'pore_pressure') / CONFINING,
            'u_min_after_2pct': float(u[after].min()) / CONFINING if after.any() else float('nan'),
            'u_final': float(u[-1]) / CONFINING, 'p_final': float(h['mean_effective_stress'][-1]),
            'q_final': float(h['deviator_stress'][-1]), 'fmax_final': float(h['max_contact_force'][-1]),
            'terzaghi': float(np.abs(h['terzaghi_residual']).max()), 'wall': s['wall_time_shear_s'],
            'prep': s['wall_time_preparation_s'], 'steps': s['dem_steps'],
            'every': s.get('engine_every'), 'strain': float(ea[-1])}


def path_distance(a, b, upto):
    """Distance between effective stress paths *a* and *b* compared at equal axial strain over [0, upto]:
    (mean of sqrt(dp'^2 + dq^2) / confining, the same over the mean of sqrt(p'^2 + q^2) along *b*)."""
    grid = np.linspace(0.0, upto, 201)

    def at(h, k):
        return np.interp(grid, h['axial_strain'], h[k])
    d = np.hypot(at(a, 'mean_effective_stress') - at(b, 'mean_effective_stress'),
                 at(a, 'deviator_stress') - at(b, 'deviator_stress'))
    size = np.hypot(at(b, 'mean_effective_stress'), at(b, 'deviator_stress'))
    return float(d.mean() / CONFINING), float(d.mean() / size.mean())


# -- writing ---------------------------------------------------------------------------------------------
def fmt(values, scale=1.0, digits=2):
    v = np.array([x for x in values if x is not None and np.isfinite(x)]) * scale
    if len(v) == 0:
        return 'n/a'
    if len(v) == 1:
        return '%.*f' % (digits, v[0])
    return '%.*f (%.*f..%.*f)' % (digits, v.mean(), digits, v.min(), digits, v.max())


def verdict(ok):
    return 'met' if ok else '**missed**'


def sensitivity_section(out, seeds, w):
    """Chaos, repeatability and the thread count: the seed-1 runs against themselves."""
    w('## Chaos, repeatability and the thread count\n')
    w('The seed-%d runs sheared again from their saved specimens with one change that leaves the physics alone. '
      'A figure that moves as far under such a change as it differs between seeds is chaos, not the code: it is '
      'then only meaningful as the spread over seeds (the table above).\n' % seeds[0])
    w('| run | changed | final u / sigma3 | final p\' [kPa] | final q [kPa] | final Fmax [N] | p\' - seed %d\'s [kPa] |'
      % seeds[0])
    w('|---|---|---|---|---|---|---|')
    for state in ('loose', 'dense'):
        base = load(out, '%s_seed%d' % (state, seeds[0]))
        rows = [('%s_seed%d' % (state, seeds[0]), 'the run above', base)]
        rows += [(name, why, load(out, name)) for name, st, _, _, why in SENSITIVITY if st == state]
        for name, why, r in rows:
            if r is None or base is None:
                w('| %s | %s | (no run) | | | | |' % (name, why))
                continue
            m, mb = metrics(*r), metrics(*base)
            same = np.array_equal(r[1]['mean_effective_stress'], base[1]['mean_effective_stress'])
            w('| %s | %s | %.3f | %.2f | %.2f | %.1f | %s |'
              % (name, why, m['u_final'], m['p_final'] / 1e3, m['q_final'] / 1e3, m['fmax_final'],
                 'identical history' if same and r is not base else '%+.2f' % ((m['p_final'] - mb['p_final']) / 1e3)))
    w('')


def seed_runs(out, seeds):
    """The runs of *seeds* in *out* that wrote a summary: state -> list of (seed, (summary, history))."""
    runs = {st: [(k, load(out, '%s_seed%d' % (st, k))) for k in seeds] for st in ('loose', 'dense')}
    return {st: [(k, r) for k, r in v if r is not None] for st, v in runs.items()}


def graded_section(out, seeds, w, figdir, rel, equal):
    """The graded specimens' runs in *out* (``--graded``), against the equal balls' *equal* runs (state -> list of
    (seed, run)), under their own provenance line: they ran on another commit than the rest."""
    runs = seed_runs(out, seeds)
    if not runs['loose'] and not runs['dense']:
        return
    info = run_info(out)
    fuzz = info.get('rRelFuzz', '?')
    w('## Graded specimens (rRelFuzz %s)\n' % fuzz)
    w(info['header'])
    w('The same tests with graded balls: radii uniform in r (1 +- %s), as YADE\'s makeCloud draws them, the mean '
      'radius and the void ratio targets of the equal-ball specimens (%s of wall time, %s). These runs came after '
      'the strain fit began to weigh each member by its volume; that weight is exactly 1 for equal balls, so the '
      'equal-ball runs above stand for this code as well (a loose run to 2 %% repeated on the weighted code gave the '
      'same history to the last printed digit). The question is qualitative: does the loose specimen still '
      'liquefy (u at least 0.8 of the confining pressure from 2 %% on, final p\' at most 10 kPa) and the dense one '
      'still dilate (final u < 0, final p\' above the confining pressure)?\n' % (fuzz, info['wall_time'], info['jobs']))
    w('| run | balls | e0_cell | u/conf at 2 % | min u/conf after 2 % | u/conf end | final p\' [kPa] | final q [kPa] | '
      'final max force [N] | against those criteria |')
    w('|---|---|---|---|---|---|---|---|---|---|')
    for st in ('loose', 'dense'):
        for k, r in runs[st]:
            x = metrics(*r)
            if st == 'loose':
                checks = {'u stays': x['u_min_after_2pct'] >= 0.8, "p'": x['p_final'] <= 10e3}
            else:
                checks = {'u<0': x['u_final'] < 0, "p' > sigma3": x['p_final'] > CONFINING}
            missed = [c for c, ok in checks.items() if not ok]
            behaviour = ('liquefies' if st == 'loose' else 'dilates') if not missed else 'missed: ' + ', '.join(missed)
            w('| %s seed %d | %d | %.3f | %.2f | %.2f | %.2f | %.1f | %.1f | %.2f | %s |'
              % (st, k, x['n_balls'], x['e0_cell'], x['u_2pct'], x['u_min_after_2pct'], x['u_final'], x['p_final'] / 1e3,
                 x['q_final'] / 1e3, x['fmax_final'], behaviour))
    w('')
    for st in ('loose', 'dense'):
        hs = [('graded, seed %d, e0 %.2f' % (k, r[0]['e0_cell']), r[1]) for k, r in runs[st]]
        hs += [('equal balls, seed %d' % k, r[1]) for k, r in equal[st][:1]]
        if hs:
            plots.stress_path(hs, os.path.join(figdir, 'graded_%s_stress_path.png' % st),
                              title='%s, graded (rRelFuzz %s): effective stress paths' % (st, fuzz))
            plots.pore_pressure(hs, os.path.join(figdir, 'graded_%s_pore_pressure.png' % st), confining=CONFINING,
                                title='%s, graded: excess pore pressure' % st)
            w('![graded %s stress paths](%s/graded_%s_stress_path.png) ![graded %s pore pressure](%s/graded_%s_pore_pressure.png)\n'
              % (st, rel, st, st, rel, st))


def run_info(out):
    """What :func:`main` recorded of the runs in *out* (commit, command, wall time); kept by --report-only."""
    path = os.path.join(out, 'run_info.json')
    if not os.path.exists(path):
        return {'header': '*Generated from runs of unknown origin in `%s` (no run_info.json).*\n' % out,
                'wall_time': 'unknown', 'jobs': 'unknown', 'omp_threads': 'unknown', 'cores': os.cpu_count()}
    with open(path) as f:
        return json.load(f)


def seed_figures(out, runs, figdir, seeds):
    """Each state's stress paths and pore pressures over *runs* (state -> list of (seed, run)); with both states
    run, the first seed's on the same axes, and its contact networks and Terzaghi residuals."""
    for st in ('loose', 'dense'):
        hs = [('seed %d, e0 %.2f' % (k, r[0]['e0_cell']), r[1]) for k, r in runs[st]]
        if hs:
            plots.stress_path(hs, os.path.join(figdir, '%s_stress_path.png' % st), title='%s: effective stress paths' % st)
            plots.pore_pressure(hs, os.path.join(figdir, '%s_pore_pressure.png' % st), confining=CONFINING,
                                title='%s: excess pore pressure' % st)
    both = [('%s seed %d' % (st, k), r[1]) for st in ('loose', 'dense') for k, r in runs[st][:1]]
    if len(both) == 2:
        plots.stress_path(both, os.path.join(figdir, 'loose_dense_stress_path.png'), title='loose and dense (seed %d)' % seeds[0])
        plots.pore_pressure(both, os.path.join(figdir, 'loose_dense_pore_pressure.png'), confining=CONFINING)
        for st in ('loose', 'dense'):
            k = runs[st][0][0]
            plots.contact_network(output.read_contacts(os.path.join(out, '%s_seed%d' % (st, k), 'contacts_final.csv')),
                                  os.path.join(figdir, '%s_contact_network.png' % st), title='%s seed %d, end' % (st, k))
            plots.terzaghi(runs[st][0][1][1], os.path.join(figdir, '%s_terzaghi.png' % st), CONFINING)


def introduction(out, strain, w):
    """The title, the provenance of the runs in *out* and what they ran."""
    w('# Validation: undrained triaxial tests against the reference paper\n')
    info = run_info(out)
    w(info['header'])
    w('Every number and figure below is what that run measured (%s of wall time, %s, OpenMP threads %s, on a '
      'machine of %s cores), from the files it wrote under `%s/`. Cylindrical cell (24 plates, servo on the total lateral '
      'stress), paper Table 1 materials, 20 kPa, top platen at 0.01 m/s, closed boundaries, fluid modulus 2.0x10^6.5 Pa '
      '(Table 1; the paper\'s text says 2.3x10^6.5), k = 1e-3 m/s, `--mode coupled` (the engine picks `every` itself), '
      'to %.0f %% axial strain. Void ratio: whole cell (`e0_cell`, the paper\'s definition for a specimen) and more than '
      'one ball diameter from every wall (`e0_inner`); see doc/specimens.md.\n'
      % (info['wall_time'], info['jobs'], info['omp_threads'], info['cores'], os.path.relpath(out, ROOT), 100 * strain))


def paper_table(L, D, w):
    """The measured figures over the seeds (the :func:`metrics` of the loose *L* and dense *D* runs) beside the
    paper's and the issue's targets."""
    w('Mean (min..max) over the seeds. Pore pressure u as a fraction of the confining pressure.\n')
    w('| quantity | loose: measured | loose: paper | loose: target | dense: measured | dense: paper | dense: target |')
    w('|---|---|---|---|---|---|---|')

    def col(ms, key, scale=1.0, digits=2):
        return fmt([x[key] for x in ms], scale, digits)
    w('| e0 (whole cell) | %s | 1.03 | 1.03 +- 0.02 | %s | 0.80 | 0.80 +- 0.02 |' % (col(L, 'e0_cell', 1, 3), col(D, 'e0_cell', 1, 3)))
    w('| e0 (inner) | %s | | | %s | | |' % (col(L, 'e0_inner', 1, 3), col(D, 'e0_inner', 1, 3)))
    w('| balls | %s | | | %s | | |' % (col(L, 'n_balls', 1, 0), col(D, 'n_balls', 1, 0)))
    w('| u / confining at 2 %% | %s | ~0.9 (Fig. 6) | >= 0.8 | %s | < 0 | |' % (col(L, 'u_2pct'), col(D, 'u_2pct')))
    w('| min u / confining after 2 %% | %s | | >= 0.8 (stays) | %s | | |' % (col(L, 'u_min_after_2pct'), col(D, 'u_min_after_2pct')))
    w('| u / confining, end | %s | | | %s | negative | < 0 |' % (col(L, 'u_final'), col(D, 'u_final')))
    w('| final p\' [kPa] | %s | 5 | <= 10 | %s | 130 | 65..260 |' % (col(L, 'p_final', 1e-3, 1), col(D, 'p_final', 1e-3, 1)))
    w('| final q [kPa] | %s | | | %s | | |' % (col(L, 'q_final', 1e-3, 1), col(D, 'q_final', 1e-3, 1)))
    w('| final max contact force [N] | %s | 2.6 | 1..10 | %s | 87.7 | 40..180 |' % (col(L, 'fmax_final', 1, 2), col(D, 'fmax_final', 1, 1)))
    w('| max abs Terzaghi residual / confining | %s | | < 0.10 | %s | | < 0.10 |' % (col(L, 'terzaghi', 1, 3), col(D, 'terzaghi', 1, 3)))
    w('')


def missed_targets(state, x):
    """The names of the issue's targets that a run of *state* with :func:`metrics` *x* missed."""
    if state == 'loose':
        checks = {'e0': abs(x['e0_cell'] - 1.03) <= 0.02, 'u 2%': x['u_2pct'] >= 0.8,
                  'u stays': x['u_min_after_2pct'] >= 0.8, "p'": x['p_final'] <= 10e3,
                  'force': 1 <= x['fmax_final'] <= 10}
    else:
        checks = {'e0': abs(x['e0_cell'] - 0.80) <= 0.02, 'u<0': x['u_final'] < 0,
                  "p'": 65e3 <= x['p_final'] <= 260e3, 'force': 40 <= x['fmax_final'] <= 180}
    checks['Terzaghi'] = x['terzaghi'] < 0.10
    return [c for c, ok in checks.items() if not ok]


def seed_table(runs, m, w):
    """Each seed's run of *runs* (state -> list of (seed, run)), its :func:`metrics` in *m*, against the targets."""
    w('Per seed, against the targets of the issue:\n')
    w('| run | e0_cell | u/conf at 2 % | min u/conf after 2 % | final p\' [kPa] | final max force [N] | Terzaghi | verdict |')
    w('|---|---|---|---|---|---|---|---|')
    for st in ('loose', 'dense'):
        for (k, _), x in zip(runs[st], m[st]):
            missed = missed_targets(st, x)
            w('| %s seed %d | %.3f | %.2f | %.2f | %.1f | %.2f | %.3f | %s |'
              % (st, k, x['e0_cell'], x['u_2pct'], x['u_min_after_2pct'], x['p_final'] / 1e3, x['fmax_final'],
                 x['terzaghi'], 'all met' if not missed else 'missed: ' + ', '.join(missed)))
    w('')


def paper_section(runs, rel, w):
    """The seeds' runs (state -> list of (seed, run)) against the paper: over the seeds, per seed, and the figures
    of :func:`seed_figures` (in *rel*, relative to the document)."""
    m = {st: [metrics(*r) for _, r in v] for st, v in runs.items()}
    w('## Against the paper (seeds %s)\n' % ', '.join(str(k) for k, _ in runs['loose']))
    paper_table(m['loose'], m['dense'], w)
    seed_table(runs, m, w)
    for st in ('loose', 'dense'):
        w('![%s stress paths](%s/%s_stress_path.png) ![%s pore pressure](%s/%s_pore_pressure.png)\n'
          % (st, rel, st, st, rel, st))
    w('Loose and dense on the same axes (the paper\'s Figs. 5 and 6), and the normal contact force networks at the '
      'end (its Fig. 7; line width by force, ball-wall contacts in red):\n')
    w('![both](%s/loose_dense_stress_path.png) ![both](%s/loose_dense_pore_pressure.png)\n' % (rel, rel))
    w('![loose forces](%s/loose_contact_network.png) ![dense forces](%s/dense_contact_network.png)\n' % (rel, rel))


def terzaghi_section(rel, w):
    """How the Terzaghi residual is measured, and its figures (in *rel*)."""
    w('## Terzaghi\'s principle in the discrete model\n')
    w('Each history row compares the mean total stress the walls put on the specimen (`boundary_mean_stress`: '
      'the boundary average -1/(3V) sum f.(x - x0) of the wall-ball contact forces, friction included, and of the '
      'reactions to the walls\' pore forces) with the contacts\' Love-Weber mean stress plus the mean pore pressure. '
      'Their difference over the confining pressure is `terzaghi_residual`. The boundary average is used, not the '
      'platen stress, because wall friction lets the side walls carry axial load: one platen\'s stress is not the '
      'specimen\'s mean (with the paper\'s lateral wall friction the top platen read several times the bottom one in '
      'our runs; see below).\n')
    w('![loose](%s/loose_terzaghi.png) ![dense](%s/dense_terzaghi.png)\n' % (rel, rel))


def wall_friction_section(out, seeds, w):
    """The first seed's runs with a frictionless lateral wall against those with the paper's 0.6 on it."""
    w('## Lateral wall friction: the paper\'s 0.6 against a membrane\n')
    w('The paper gives friction 0.6 for ball and wall elements. On rigid lateral walls that move only radially, '
      'the balls slide down along them as the top platen descends, and the side walls carry axial load by '
      'friction, as a silo does. A laboratory membrane moves with the soil and carries none. The scripts '
      'therefore default to a frictionless lateral wall (`--lateral-friction 0`) and keep 0.6 on the platens; '
      'the paper-literal setting is run here for seed %d:\n' % seeds[0])
    w('| run | e0_cell | u/conf at 2 % | u/conf end | final p\' [kPa] | final max force [N] | top / bottom platen stress at the end [kPa] |')
    w('|---|---|---|---|---|---|---|')
    for st in ('loose', 'dense'):
        for name, label in (('%s_seed%d' % (st, seeds[0]), 'lateral friction 0 (default)'),
                            ('%s_paper_wall_friction' % st, 'lateral friction 0.6 (paper)')):
            r = load(out, name)
            if r is None:
                continue
            x = metrics(*r)
            w('| %s, %s | %.3f | %.2f | %.2f | %.1f | %.2f | %.0f / %.0f |'
              % (st, label, x['e0_cell'], x['u_2pct'], x['u_final'], x['p_final'] / 1e3, x['fmax_final'],
                 r[1]['top_stress'][-1] / 1e3, r[1]['bottom_stress'][-1] / 1e3))
    w('')


def cross_check(out, state, seed, cross_strain):
    """The coupled runs of *state* and *seed* at Ew x1, x10 and x100 against its constant-volume run, over axial
    strain [0, *cross_strain*]: (the constant-volume run, the coupled runs, their :func:`path_distance` to it, their
    volumetric strains and shear wall times up to *cross_strain*); None if a run is missing."""
    cv = load(out, '%s_constant_volume' % state)
    seq = [load(out, '%s_seed%d' % (state, seed))] + [load(out, '%s_Ew_x%d' % (state, f)) for f in (10, 100)]
    if cv is None or any(r is None for r in seq):
        return None
    dist = [path_distance(r[1], cv[1], cross_strain) for r in seq]
    evs = [output.value_at(r[1], cross_strain, 'volumetric_strain') for r in seq]
    # the x1 runs went on to --strain: their wall time is counted over the cross-check's range only
    walls = [r[0]['wall_time_shear_s'] * min(1.0, cross_strain / r[1]['axial_strain'][-1]) for r in seq]
    return cv, seq, dist, evs, walls


def cross_check_figure(state, cv, seq, cross_strain, path):
    """The stress paths of :func:`cross_check`'s runs up to *cross_strain*, into *path*."""
    hs = [('Ew x1', seq[0][1]), ('Ew x10', seq[1][1]), ('Ew x100', seq[2][1]), ('constant volume, no fluid', cv[1])]
    hs = [(lab, {k: v[v_ok] for k, v in h.items()}) for lab, h in hs
          for v_ok in [h['axial_strain'] <= cross_strain + 1e-9]]
    plots.stress_path(hs, path, title='%s: towards constant volume' % state)


def cross_check_section(out, seeds, cross_strain, figdir, rel, w):
    """The first seed's coupled runs as Ew grows against constant volume without fluid (:func:`cross_check`)."""
    w('## Cross-check: constant-volume shearing without fluid\n')
    w('The same specimens (seed %d) sheared at constant volume with no fluid (the standard DEM emulation of an '
      'undrained test; its pore pressure is the equivalent one, confining minus lateral wall stress), against the '
      'coupled method with the fluid modulus x1, x10 and x100. As Ew grows, the coupled path must approach the '
      'constant-volume one. Distance: mean over axial strain 0..%.0f %% of sqrt(dp\'^2 + dq^2), at equal axial '
      'strain, over the confining pressure, and (in brackets) over the mean size sqrt(p\'^2 + q^2) of the '
      'constant-volume path.\n' % (seeds[0], 100 * cross_strain))
    w('| state | Ew x1 | Ew x10 | Ew x100 | volumetric strain at the end, x1 / x10 / x100 | wall time x1 / x10 / x100 / constant volume [s] |')
    w('|---|---|---|---|---|---|')
    for st in ('loose', 'dense'):
        c = cross_check(out, st, seeds[0], cross_strain)
        if c is None:
            continue
        cv, seq, dist, evs, walls = c
        w('| %s | %s | %.2g / %.2g / %.2g | %.0f / %.0f / %.0f / %.0f |'
          % ((st, ' | '.join('%.3g (%.2f)' % d for d in dist)) + tuple(evs) + tuple(walls) + (cv[0]['wall_time_shear_s'],)))
        cross_check_figure(st, cv, seq, cross_strain, os.path.join(figdir, '%s_constant_volume.png' % st))
    w('\n(wall times of the x1 runs are scaled to the cross-check\'s strain range.)\n')
    w('![loose](%s/loose_constant_volume.png) ![dense](%s/dense_constant_volume.png)\n' % (rel, rel))


def wall_time_section(out, seeds, w):
    """The first seed's wall times with the fluid, dry and at constant volume."""
    w('## Wall times (this machine, 2 cores, runs two at a time)\n')
    w('| run | DEM steps | shear [s] | preparation [s] | fluid update every |')
    w('|---|---|---|---|---|')
    for st in ('loose', 'dense'):
        for name in ('%s_seed%d' % (st, seeds[0]), '%s_dry' % st, '%s_constant_volume' % st):
            r = load(out, name)
            if r is not None:
                w('| %s | %d | %.0f | %.0f | %s |' % (name, r[0]['dem_steps'], r[0]['wall_time_shear_s'],
                                                     r[0]['wall_time_preparation_s'], r[0].get('engine_every', '-')))
    w('')


def discussion(doc, w):
    """The discussion written by hand beside *doc* (validation-discussion.md), if there is one."""
    notes = os.path.join(os.path.dirname(doc), 'validation-discussion.md')
    if os.path.exists(notes):
        with open(notes) as f:
            w(f.read())


def report(out, doc, seeds, strain, cross_strain, graded_out=None, dense_gap_out=None):
    """Write *doc* and its figures (figures/validation/ beside it) from the runs in *out*, and from the graded
    runs in *graded_out* and the dense gap's in *dense_gap_out* if given."""
    figdir = os.path.join(os.path.dirname(doc), 'figures', 'validation')
    os.makedirs(figdir, exist_ok=True)
    rel = os.path.relpath(figdir, os.path.dirname(doc))
    lines = []
    w = lines.append
    runs = seed_runs(out, seeds)
    seed_figures(out, runs, figdir, seeds)
    introduction(out, strain, w)
    paper_section(runs, rel, w)
    terzaghi_section(rel, w)
    wall_friction_section(out, seeds, w)
    cross_check_section(out, seeds, cross_strain, figdir, rel, w)
    sensitivity_section(out, seeds, w)
    if dense_gap_out:
        dense_gap.section(load, run_info, dense_gap_out, out, seeds, strain, figdir, rel, w)
    if graded_out:
        graded_section(graded_out, seeds, w, figdir, rel, runs)
    wall_time_section(out, seeds, w)
    discussion(doc, w)
    with open(doc, 'w') as f:
        f.write('\n'.join(lines) + '\n')
    print('validate_triaxial: wrote %s and figures in %s' % (doc, figdir))
