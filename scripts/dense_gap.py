"""The dense gap of doc/validation.md: the dense cylinder test with one change from the default per row, 3 seeds.

The paper's dense test ends at p' 130 kPa and a largest contact force of 87.7 N; ours at several times both. Each
row here changes one thing and nothing else, to see which of them moves the result into the bands (p' 65..260 kPa,
Fmax 40..180 N). The runs (``validate_triaxial.py --dense-gap``) shear each seed's default specimen of the main
validation run again (``--specimen``), except the row that prepares a specimen of its own.

:data:`VARIANTS` names the runs; :func:`jobs` makes them for the runner; :func:`section` writes the section.
"""
import os

import numpy as np

from msflow import triaxial_output as output
from msflow import triaxial_plots as plots
from msflow import vtk_output
from msflow.paper import PAPER_TEXT_FLUID_MODULUS

#: The issue's bands around the paper's dense result: final p' [Pa] and final largest contact force [N].
P_BAND, F_BAND = (65e3, 260e3), (40.0, 180.0)
#: Absolute pressures of the cavitation row [Pa]: water cavitates near absolute zero (its vapour pressure, 2.3 kPa at
#: 20 C, is nothing at these stresses); with no back pressure applied the pore water starts at one atmosphere.
CAVITATION, ATMOSPHERE = 0.0, 101.3e3
#: Axial strains at which the default runs are read again, for the row "the test ended earlier".
EARLIER_ENDS = (0.10, 0.15)

#: Rows the section's figures leave out: they end at several times the others' stresses (the table has them).
FIGURE_LEAVES_OUT = ('lateral_friction', 'paper_forces')

#: (name, what changed, the script's options, whether it shears the default specimen of its seed)
VARIANTS = [
    ('e0_inner', 'specimen prepared toward e0_inner = 0.80 (the void ratio inside, one ball diameter from every wall; '
                 'what it reached is in its column)',
     ['--e0-inner', '0.80'], False),
    ('text_modulus', "the paper's text modulus 2.3x10^6.5 Pa instead of Table 1's 2.0x10^6.5",
     ['--fluid-modulus', repr(PAPER_TEXT_FLUID_MODULUS)], True),
    ('lateral_friction', "lateral wall friction 0.6 (the paper's for every wall) instead of 0", ['--lateral-friction', '0.6'],
     True),
    ('paper_forces', "the paper's force model (u pi r^2 on balls, its area formula on walls)", ['--force-model', 'paper'],
     True),
    ('cavitation', 'cavitation: water at %.0f kPa absolute at zero excess pressure, cavitating at %.0f kPa absolute'
     % (ATMOSPHERE / 1e3, CAVITATION / 1e3),
     ['--cavitation-pressure', repr(CAVITATION), '--back-pressure', repr(ATMOSPHERE)], True),
]


def jobs(seeds, strain, main_out):
    """The runs of :data:`VARIANTS` for every seed, as (name, state, options, specimen path or None)."""
    out = []
    for name, _, options, from_default in VARIANTS:
        for seed in seeds:
            specimen = os.path.join(main_out, 'dense_seed%d' % seed, 'specimen.yade.gz') if from_default else None
            extra = [] if from_default else ['--seed', str(seed)]
            out.append(('%s_seed%d' % (name, seed), 'dense', extra + options + ['--strain', str(strain), '--vtk', '0'],
                        specimen))
    return out


def row_values(summary, history, at=None):
    """The table's columns of one run, at its end or at axial strain *at*."""
    def value(key):
        return float(history[key][-1]) if at is None else output.value_at(history, at, key)
    return {'e0_cell': summary['e0_cell'], 'e0_inner': summary['e0_inner'], 'u': value('pore_pressure'),
            'p': value('mean_effective_stress'), 'q': value('deviator_stress'), 'fmax': value('max_contact_force'),
            'ev': value('volumetric_strain')}


def in_bands(x):
    return P_BAND[0] <= x['p'] <= P_BAND[1] and F_BAND[0] <= x['fmax'] <= F_BAND[1]


def _spread(values, scale, digits):
    v = np.asarray(values, dtype=float) * scale
    return '%.*f (%.*f..%.*f)' % (digits, v.mean(), digits, v.min(), digits, v.max())


def _write_row(label, xs, w):
    def col(key, scale=1.0, digits=1):
        return _spread([x[key] for x in xs], scale, digits)
    w('| %s | %s | %s | %s | %s | %s | %s | %s | %d of %d |'
      % (label, col('e0_cell', 1, 3), col('e0_inner', 1, 3), col('u', 1e-3), col('p', 1e-3), col('q', 1e-3),
         col('fmax'), col('ev', 100, 2), sum(in_bands(x) for x in xs), len(xs)))


def _runs(load, out, name, seeds):
    runs = [(k, load(out, '%s_seed%d' % (name, k))) for k in seeds]
    return [(k, r) for k, r in runs if r is not None]


def localisation(before, after, reach=1.6, share=0.2):
    """How much of the shear between two ball configurations (positions, same balls in the same order) the most
    sheared *share* of the balls carry: each ball's displacement gradient is fitted by least squares to its
    neighbours within *reach* ball diameters, its deviatoric strain measured as sqrt(2/3 e':e'); returns the
    *share* most strained balls' part of the sum. A uniform shear gives little more than *share* (plus the fits'
    noise); a band through the specimen, where most of the slip concentrates, gives much more."""
    d = np.asarray(after) - np.asarray(before)
    x = np.asarray(before)
    diameter = 2 * (np.prod(np.ptp(x, axis=0)) / len(x) * 0.6 / (4 / 3 * np.pi)) ** (1 / 3)  # near a ball's diameter
    strains = []
    for i in range(len(x)):
        near = np.linalg.norm(x - x[i], axis=1) < reach * diameter
        if near.sum() < 5:
            continue
        a = np.hstack([x[near] - x[i], np.ones((near.sum(), 1))])
        grad = np.linalg.lstsq(a, d[near], rcond=None)[0][:3].T
        e = 0.5 * (grad + grad.T)
        dev = e - np.trace(e) / 3 * np.eye(3)
        strains.append(np.sqrt(2 / 3 * np.sum(dev * dev)))
    g = np.sort(np.array(strains))[::-1]
    return float(g[:max(1, int(round(share * len(g))))].sum() / g.sum())


def reference_shares(n=208, seed=1):
    """:func:`localisation` of three made-up shears of *n* random points in a cylinder-sized box: uniform,
    uniform with displacement noise of 2e-5 m, and a slip across an inclined plane (the scale to read a run's
    share against)."""
    rng = np.random.default_rng(seed)
    x = rng.uniform([-0.02, 0, -0.02], [0.02, 0.1, 0.02], (n, 3))
    uniform = np.column_stack([0.005 * x[:, 0], -0.01 * x[:, 1], 0.005 * x[:, 2]])
    noise = rng.normal(0, 2e-5, x.shape)
    band = np.zeros_like(x)
    band[:, 0] = 1e-3 * np.tanh((x[:, 1] - 0.05 + 0.5 * x[:, 0]) / 0.004)
    return {'uniform': localisation(x, x + uniform), 'noisy': localisation(x, x + uniform + noise),
            'band': localisation(x, x + band)}


def _localisation_of(folder):
    """:func:`localisation` of a run's shear over 0-10 % and 10-20 % axial strain from its VTK files (NaN without)."""
    def positions(tag):
        path = os.path.join(folder, 'vtk', 'balls_%s.vtk' % tag)
        return vtk_output.read_balls(path)[0] if os.path.exists(path) else None
    at = [positions(t) for t in ('0000', '0100', '0200')]
    return tuple(localisation(a, b) if a is not None and b is not None else float('nan') for a, b in zip(at, at[1:]))


def after_ten_percent(default, main_out, w):
    """What the default runs do after 10 %: the dilation surge, the servo's hold on the lateral stress, the
    platens' share (top against bottom), the largest force, and whether the shear localises."""
    w('What the default runs do after 10 % (per seed): p\' and the volumetric strain at 10 and 20 %, the largest '
      'deviation of the lateral total stress from 20 kPa after 10 % (the servo), the top over the bottom platen\'s '
      'stress at the end (platen and lateral friction), the largest contact force at 10 and 20 %, and the share of '
      'the shear that the most sheared 20 % of the balls carry over 0-10 % and over 10-20 % (`dense_gap.localisation`, '
      'from the runs\' VTK files: each ball\'s deviatoric strain fitted to its neighbours within 1.6 diameters; on '
      + '208 made-up points a uniform shear gives %.2f, with displacement noise %.2f, and a slip across a plane %.2f: '
      '`dense_gap.reference_shares`).\n' % tuple(reference_shares()[k] for k in ('uniform', 'noisy', 'band')))
    w("| seed | p' at 10 / 20 % [kPa] | volumetric strain at 10 / 20 % [%] | lateral stress, largest deviation after "
      "10 % [%] | top / bottom at the end | Fmax at 10 / 20 % [N] | shear in the top 20 % of balls, 0-10 / 10-20 % |")
    w('|---|---|---|---|---|---|---|')
    for k, (s, h) in default:
        late = h['axial_strain'] >= 0.10
        lateral = np.abs(h['lateral_total_stress'][late] - 20e3).max() / 20e3 if late.any() else float('nan')
        early, later = _localisation_of(os.path.join(main_out, 'dense_seed%d' % k))
        w('| %d | %.0f / %.0f | %.2f / %.2f | %.1f | %.2f | %.0f / %.0f | %.2f / %.2f |'
          % (k, output.value_at(h, 0.10, 'mean_effective_stress') / 1e3, h['mean_effective_stress'][-1] / 1e3,
             100 * output.value_at(h, 0.10, 'volumetric_strain'), 100 * h['volumetric_strain'][-1], 100 * lateral,
             h['top_stress'][-1] / h['bottom_stress'][-1], output.value_at(h, 0.10, 'max_contact_force'),
             h['max_contact_force'][-1], early, later))
    w('')


def section(load, run_info, out, main_out, seeds, strain, figdir, rel, w):
    """Write the section from the runs in *out* and the default dense runs in *main_out*; nothing if none ran.
    *load* and *run_info* are validation_report's readers of a run and of a folder's provenance."""
    default = _runs(load, main_out, 'dense', seeds)
    variants = [(v, _runs(load, out, v[0], seeds)) for v in VARIANTS]
    if not default or not any(r for _, r in variants):
        return
    info = run_info(out)
    w('## The dense gap: one change at a time\n')
    w(info['header'])
    w('The dense cylinder test of the tables above, %d seeds per row, each row one change from the default and '
      'nothing else (%s of wall time, %s). Every row but the first shears the default specimen of its seed again. '
      'Mean (min..max) over the seeds, at the end of the test (%.0f %% axial strain) unless the row says otherwise; '
      'u is the excess pore pressure, volumetric strain positive in compression. The last column counts the seeds '
      'inside both of the issue\'s bands around the paper\'s dense result (p\' %.0f..%.0f kPa, Fmax %.0f..%.0f N; the '
      'paper: 130 kPa, 87.7 N).\n'
      % (len(seeds), info['wall_time'], info['jobs'], 100 * strain, P_BAND[0] / 1e3, P_BAND[1] / 1e3, F_BAND[0],
         F_BAND[1]))
    w("| run | e0_cell | e0_inner | final u [kPa] | final p' [kPa] | final q [kPa] | final Fmax [N] | volumetric "
      "strain [%] | in both bands |")
    w('|---|---|---|---|---|---|---|---|---|')
    _write_row('default (Table 1 modulus, lateral friction 0, consistent forces, no cavitation)',
               [row_values(*r) for _, r in default], w)
    for at in EARLIER_ENDS:
        _write_row('the default runs read at %.0f %% axial strain' % (100 * at), [row_values(*r, at=at) for _, r in default], w)
    for (name, what, _, _), runs in variants:
        if runs:
            _write_row(what, [row_values(*r) for _, r in runs], w)
    w('')
    after_ten_percent(default, main_out, w)
    seed = seeds[0]
    hs = [('default', dict(default)[seed][1])] if seed in dict(default) else []
    # (the rows that end far above the bands, lateral friction and the paper's forces, would flatten the rest)
    hs += [(name, dict(runs)[seed][1]) for (name, _, _, _), runs in variants
           if seed in dict(runs) and name not in FIGURE_LEAVES_OUT]
    if hs:
        plots.stress_path(hs, os.path.join(figdir, 'dense_gap_stress_path.png'),
                          title="dense seed %d, one change at a time" % seed)
        plots.pore_pressure(hs, os.path.join(figdir, 'dense_gap_pore_pressure.png'), confining=20e3,
                            title='dense seed %d: excess pore pressure' % seed)
        w('Seed %d\'s runs, without the rows that end far above the bands (%s):\n' % (seed, ', '.join(FIGURE_LEAVES_OUT)))
        w('![dense gap stress paths](%s/dense_gap_stress_path.png) ![dense gap pore pressure](%s/dense_gap_pore_pressure.png)\n'
          % (rel, rel))
