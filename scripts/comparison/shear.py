"""The sections on the shear runs: the stress paths (:func:`stress_paths`), speed against accuracy
(:func:`speed_accuracy`), how far apart the two references are (:func:`references`) and what msflow's auto
picks (:func:`auto_choice`)."""
import math

from msflow.comparison_methods import FLOWENGINE_PRESETS, G, RHO_W, label

from . import facts, figures
from .analysis import SPIKE_TOLERANCE, lateral_spikes, matched_law_rms, noise_distance, noise_floor, \
    timing_noise
from .fmt import f, figdir, image, mode_every, table
from .lookup import AUTO, COUPLED_EVERY_1, DRY, FLOWENGINE_DEFAULT, FLOWENGINE_FINEST, find, has_rows, noise_run


def _fluid_runs(runs):
    return [r for r in runs if r['method']['kind'] in ('msflow', 'flowengine') and r.get('rows')]


def stress_paths(data, out):
    """Which way the dry run's volume went in each scene, and the curves."""
    paths = figures.curves(data, figdir(out))
    L = ['## Stress paths\n']
    for state, runs in data['shear'].items():
        dry = find(runs, DRY)
        if has_rows(dry):
            last = dry['rows'][-1]
            ev = last['volumetric_strain']
            L.append('* %s: in the dry drained test the specimen %s by %.2f %% of its volume at %.1f %% axial '
                     'strain, so undrained its pore pressure goes %s.'
                     % (state, 'dilates' if ev < 0 else 'contracts', 100 * abs(ev), 100 * last['axial_strain'],
                        'negative (suction)' if ev < 0 else 'positive'))
    L.append('')
    L += [image(p, out) for p in paths]
    return '\n'.join(L), paths


def speed_accuracy(data, out):
    """Every shear run's cost and distance to both references, per scene, and the figure of the two."""
    path = figures.speed_accuracy(data, figdir(out))
    cfg = data['config']
    p3 = facts.kpa(facts.confining(data))
    L = ['## Speed against accuracy\n',
         'Distance of a run to a reference (`msflow.comparison_metrics`): d_u and d_p\' are the RMS over the '
         'axial-strain range of (u - u_ref)/%s and (p\' - p\'_ref)/%s, d = sqrt((d_u^2 + d_p\'^2)/2). '
         'References: msflow coupled every 1 (`%s`) and FlowEngine finest (`%s`). Cost is the time inside '
         '`O.run` per ball and DEM step; x dry is the cost over the dry run\'s on the same specimen.\n'
         % (p3, p3, label(data['references']['msflow']), label(data['references']['flowengine']))]
    for state, runs in data['shear'].items():
        L.append('### %s\n' % state)
        L.append(table(SPEED_COLUMNS, [_speed_row(r) for r in runs]) + '\n')
        spikes = [_spikes_text(r) for r in _fluid_runs(runs) if lateral_spikes(r)]
        if spikes:
            L.append('Samples whose total lateral stress is more than %g %% off %s (a sample every %.1f %% of '
                     'strain): %s.\n' % (100 * SPIKE_TOLERANCE, p3, 100 * cfg['strain'] / cfg['points'],
                                         '; '.join(spikes)))
    L.append(image(path, out))
    return '\n'.join(L), [path]


SPEED_COLUMNS = ['method', 'status', 'wall [s]', 'ns/ball-step', 'x dry', 'msflow chose', 'max lateral error [%]',
                 'final strain [%]', 'final u [kPa]', 'final p\' [kPa]', 'to msflow ref d_u / d_p\' / d',
                 'to FE ref d_u / d_p\' / d']


def _speed_row(r):
    last = r['rows'][-1] if r.get('rows') else {}
    dm, dfe = r['dist_msflow'], r['dist_flowengine']
    lateral = '-' if r['method']['kind'] == 'cv' or r.get('lateral_error') is None else \
        f(100 * r['lateral_error'], '%.2g')
    return [r['label'], r['status'] + (' (%s)' % r['message'] if r.get('message') else ''),
            f(r.get('wall_s'), '%.1f'), f(r.get('ns_per_ball_step'), '%.0f'), f(r.get('x_dry'), '%.2f'),
            mode_every(r, ', every '), lateral, f(100 * last.get('axial_strain', math.nan), '%.1f'),
            f(last.get('u', math.nan) / 1e3, '%.1f'), f(last.get('p_eff', math.nan) / 1e3, '%.1f'),
            '%s / %s / %s' % (f(dm['d_u']), f(dm['d_p']), f(dm['d'])),
            '%s / %s / %s' % (f(dfe['d_u']), f(dfe['d_p']), f(dfe['d']))]


def _spikes_text(r):
    off = lateral_spikes(r)
    return '%s: %d of %d (%s)' % (r['label'], len(off), len(r['rows']) - 1, ', '.join(
        '%.1f %% strain: %.1f kPa' % (100 * row['axial_strain'], row['sigma_lateral'] / 1e3) for row in off[:4])
        + (' ...' if len(off) > 4 else ''))


def references(data, out):
    """How far apart the two references are, against the noise floor, the matched law and the two grids."""
    L = ['### The two references\n']
    for state, runs in data['shear'].items():
        L += _reference_distances(state, runs)
    p3 = facts.kpa(facts.confining(data))
    L.append('\nBoth engines obey the matched law: the table below gives, for every fluid run, the RMS over the run of '
             '(u - Ew eps_v) / %s, eps_v the cell\'s volumetric strain from the walls (compression positive).\n' % p3)
    rows = [[state, r['label'], f(matched_law_rms(r), '%.2g')]
            for state, runs in data['shear'].items() for r in _fluid_runs(runs)]
    if rows:
        L.append(table(['scene', 'run', 'RMS (u - Ew eps_v) / %s' % p3], rows) + '\n')
    L.append(two_grids(facts.mean_members(find(runs, COUPLED_EVERY_1) for runs in data['shear'].values())))
    for state, runs in data['shear'].items():
        fd, ff = find(runs, FLOWENGINE_DEFAULT), find(runs, FLOWENGINE_FINEST)
        if has_rows(fd, ff):
            L.append('* %s: FlowEngine default against FlowEngine finest (meshUpdateInterval %d against %d): d = %s.'
                     % (state, FLOWENGINE_PRESETS['default']['meshUpdateInterval'],
                        FLOWENGINE_PRESETS['finest']['meshUpdateInterval'], f(fd['dist_flowengine']['d'])))
    L.append('')
    return '\n'.join(L), []


def _reference_distances(state, runs):
    L = []
    m, fe = find(runs, COUPLED_EVERY_1), find(runs, FLOWENGINE_FINEST)
    if has_rows(m, fe):
        d = m['dist_flowengine']
        L.append('* %s: the two references are d = %s apart (d_u %s, d_p\' %s).' % (state, f(d['d']), f(d['d_u']),
                                                                                    f(d['d_p'])))
    dn = noise_distance(runs)
    if dn is not None:
        L.append('  Noise floor: msflow auto with Ew changed by %.2g %% is d = %s (d_u %s, d_p\' %s) from msflow auto. '
                 'The undrained DEM is chaotic (the skeleton\'s volume change sets u, u sets p\', and p\' the '
                 'skeleton\'s stiffness and its volume change: a suction makes a dilatant skeleton stiffer and '
                 'more dilatant, and a contractive one near zero p\' liquefies at a moment small differences '
                 'decide), so distances of this order separate runs that differ by nothing physical.'
                 % (100 * (facts.noise_factor(runs) - 1), f(dn['d']), f(dn['d_u']), f(dn['d_p'])))
    repeat = timing_noise(runs)
    if repeat is not None:
        L.append('  Timing noise: the dry run repeated at the end of the %s runs cost %.2f x the first one.'
                 % (state, repeat))
    return L


def two_grids(members):
    """How the two references' grids differ; *members*: balls per measurement sphere (None: not recorded)."""
    return TWO_GRIDS % ('%gR' % facts.engine_default('sphereFactor'),
                        'the ~%.0f balls' % members if members else 'the balls')


TWO_GRIDS = (
    'So u differs between two runs only as far as the volume change of the skeleton differs, and that '
    'depends on how each engine pushes on the balls. The two references model the same fluid on different '
    'grids. FlowEngine\'s pores are the tetrahedra of the regular Delaunay triangulation of the balls: each '
    'pore\'s pressure follows the change of *its* void volume, fluid flows through throats whose conductance '
    'comes from the local geometry, and the force on a ball integrates the pore pressures over its surface; '
    'the network is rebuilt every `meshUpdateInterval` steps, with the pressures carried over. msflow\'s '
    'pores are overlapping measurement spheres of radius %s: each pressure follows the least-squares strain of '
    '%s cutting the sphere (a smoothed strain), the force on a ball is the seepage force of the '
    'fitted pressure gradient, and the cell-volume constraint makes the mean follow the walls\' volume. '
    'With drainage far faster than loading, both fields are nearly uniform; the local differences then '
    'change the balls\' paths, and in a dilatant undrained test any change of path is amplified (suction '
    'raises p\', which makes the skeleton stiffer and more dilatant). A distance between the references '
    'of the order of the noise floor means they agree as closely as two runs of either can; a distance of a '
    'method to either reference that is below the references\' distance to each other cannot rank it.\n')


def auto_choice(data, out):
    """The mode and interval msflow's auto chose in each scene, the drainage number behind it, and what the
    finer coupled model adds."""
    L = ['## What msflow\'s auto picks, and why\n']
    lines = []
    safety, cap = facts.interval_rule()
    for state, runs in data['shear'].items():
        a = find(runs, AUTO)
        if a and a.get('chosen_mode'):
            lines.append('* %s box: **%s**, every %s DEM steps (automatic interval: %g x the lag at which the '
                         'fluid spring on a ball would make the lagged update unstable, at most %d); the engine\'s '
                         'reason: "%s".' % (state, a['chosen_mode'], a.get('chosen_every'), safety, cap,
                                            a.get('why') or 'drainage number %s' % f(a.get('drainage_number'))))
    lines.append('\n' + _drainage(data))
    for state, runs in data['shear'].items():
        lines += _lumped_against_coupled(state, runs)
    L.append('\n'.join(lines) + '\n')
    return '\n'.join(L), []


def _drainage(data):
    """The drainage number's parts in each scene, as its auto run recorded them, and what the number implies."""
    runs = facts.shear_runs(data)
    c = facts.fluid(runs, 'permeability') * facts.fluid(runs, 'fluid_modulus') / (RHO_W * G)
    autos = [(state, find(r, AUTO)) for state, r in data['shear'].items()]
    parts = [p for p in (_drainage_times(state, a, c) for state, a in autos if a) if p]
    text = ('The drainage number is (L^2/c) / (time for 1 %% axial strain), with c = k Ew/(rho_w g) = %.3g m2/s%s.'
            % (c, ' (%s)' % '; '.join(parts) if parts else ''))
    text += (' These figures take the platen\'s set speed; the engine\'s reason quotes the number of its last judgement,'
             ' from the fastest wall speed of that update (the servo-driven side walls included), so it moves with the'
             ' shear\'s own course (and with any change that moves the shear), not with the specimen.')
    lumped = [(state, a) for state, a in autos if a and a.get('chosen_mode') == 'lumped']
    if lumped:
        below = sorted(set(a['method'].get('lumpedBelow', facts.engine_default('lumpedBelow')) for _, a in lumped))
        text += (' %s: the drainage number is below %s, so pressure evens out across the specimen far faster than the '
                 'load changes it, and one lumped pressure of the closed cell is the model the scene needs; the table '
                 'above shows what the finer models add (their distance to the lumped run) and what they cost.'
                 % (' and '.join(state for state, _ in lumped).capitalize(), ' / '.join('%g' % b for b in below)))
    for state, a in autos:
        if a and a.get('chosen_mode') and a['chosen_mode'] != 'lumped':
            text += ' %s: auto chose %s (for the reason above), not one lumped pressure.' % (state.capitalize(),
                                                                                           a['chosen_mode'])
    return text


def _drainage_times(state, auto, c):
    """'<scene>: L, the drainage time and the time for 1 % strain', from what the auto run recorded (older runs
    did not record the cell's size: None)."""
    st = auto.get('settings') or {}
    if not (st.get('extent') and st.get('height') and st.get('velocity')):
        return None
    return ('%s: L = %.3g m, the cell\'s largest extent: drainage time %.3g s, against %.3g s for 1 %% strain at %g m/s'
            % (state, st['extent'], st['extent'] ** 2 / c, 0.01 * st['height'] / st['velocity'], st['velocity']))


def _lumped_against_coupled(state, runs):
    a, m = find(runs, AUTO), find(runs, COUPLED_EVERY_1)
    if not has_rows(a, m):
        return []
    d = a['dist_msflow']
    mode = a.get('chosen_mode') or 'auto'
    L = ['* %s: %s against coupled every 1: d = %s (d_u %s, d_p\' %s) at %s x the cost '
         '(%.2f x dry against %.2f x dry).'
         % (state, mode + ' (auto)' if a.get('chosen_mode') else mode, f(d['d']), f(d['d_u']), f(d['d_p']),
            f(a['x_dry'] / m['x_dry'] if m.get('x_dry') else math.nan, '%.2f'), a['x_dry'], m['x_dry'])]
    nf = noise_floor(runs)
    if nf:
        L.append('  The noise floor (the same %s run with Ew x%.4g) is d = %s: the %s model is %s.'
                 % (noise_run(runs).get('chosen_mode') or 'auto', facts.noise_factor(runs), f(nf), mode,
                    'within it, i.e. the coupled method adds nothing measurable here' if d['d'] <= nf else
                    '%.1f x farther than that from coupled every 1' % (d['d'] / nf)))
    return L
