"""Stress-controlled cyclic undrained triaxial test, as a user runs it::

    yade -n -x scripts/cyclic_triaxial.py [--state loose|medium|dense] [--csr 0.2] [--cell cylinder|box] ...

A specimen is prepared at 20 kPa (:func:`msflow.specimen.prepare`, or loaded with ``--specimen``); once its
lateral wall has the test's friction it is settled again until it stops creeping (:meth:`Run.after_friction_change`,
:data:`SETTLE_UNBALANCED`). The pore fluid is closed in the cell (:class:`msflow.MeasurementSphereFlowEngine`)
and the deviator is cycled, q(t) = q_cyc s(f t) with q_cyc = CSR x 2 sigma3' (sigma3' the effective confining
stress at the start, 20 kPa) and s a sine or a triangle wave of amplitude 1, by a stress-controlled top platen
(the cell's :meth:`~msflow.cells.Cell.hold_axial_stress`); the bottom platen is still and the lateral total
stress is held at sigma3. ``--mode constant-volume`` has no fluid: the lateral walls keep the volume and the
platen holds their stress plus q(t). The test stops when the specimen has liquefied by both criteria, recorded
apart: the pore pressure ratio r_u = u / sigma3' reaches 0.95, and the double-amplitude axial strain of a cycle
reaches 5 %; or ``--stop-after`` cycles after the first of them; or at ``--max-cycles``, "not liquefied".

Rate: the run reports the largest inertia number I = |d eps_a / dt| d sqrt(rho_s / p') of each cycle (d the
mean ball diameter; below about 1e-3 the DEM is quasi-static). The default 5 Hz makes a cycle about 90,000 DEM
steps with the paper's balls. It is not slow enough: on the medium specimen at CSR 0.2 N_L fell from 22.5 cycles
at 5 Hz to 14.1 at 2.5 and 11.5 at 1.25 Hz (doc/cyclic.md, "Loading rate"), so give ``--frequency`` 1-2 Hz where
N_L itself matters, at 3-5 times the cost. That rate is the soft fluid's, not inertia's: the dry shortcut at
constant volume does not liquefy sooner when loaded more slowly, a pressure that evens out ten times faster
changes N_L little, and N_L falls towards the shortcut's as Ew grows to water's (doc/notes/cyclic-rate-dry.md,
cyclic-fluid.md). The deviator the platen achieved
(its first harmonic per cycle, :func:`msflow.resistance.harmonic`) is in cycles.csv, and the summary has its median over the
cycles before liquefaction (:func:`msflow.resistance.achieved_amplitude`); the run warns when that is more than
10 % off q_cyc. The servo counts the platen's contact stiffness, far above the soft specimen's behind it, so
it trails a fast load: on the loose specimen at CSR 0.15 and 10 Hz the platen's stress lagged the goal by 0.5
kPa at the compression peak and 1.2 kPa at the extension peak, and the bottom platen's stress differed from the
top's by up to 0.9 kPa (doc/cyclic.md fits N_L against the achieved CSR as well as the nominal one).

Writes to ``--out`` (default ``results/cyclic_<state>_csr<CSR>``): history.csv (the monotonic test's
columns, ``time`` giving the cycle), cycles.csv (per cycle: peak r_u, double-amplitude strain, inertia
number), summary.json (N_L by each criterion), figures (butterfly.png: q against p'; loops.png: q
against the axial strain; cycles.png: r_u and the axial strain against the cycles) and VTK files at the
``--vtk-cycles``.
"""
import argparse
import csv
import math
import os
import time

import numpy as np
from yade import O

from . import resistance
from . import specimen as specimens
from . import triaxial
from . import triaxial_options
from . import triaxial_output as output
from . import triaxial_plots as plots
from .paper import PAPER_FLUID_MODULUS, PAPER_PERMEABILITY

STATES = ('loose', 'medium', 'dense')
RU_LIQUEFIED = resistance.RU_LIQUEFIED  #: r_u at liquefaction
#: Unbalanced force below which the specimen is at rest before the cycles. The preparation's 0.01 leaves the loose
#: specimen creeping once its lateral wall turns frictionless: held at constant volume, its p' then fell from 20
#: to 3.4 kPa in 2,200 steps with no load at all; settled to 0.001 (330,000 steps, 53 s, the void ratio 1.6 %
#: lower) it held 20.1 kPa (measured on the loose cylinder, seed 1). Under a held stress that creep, not the
#: cycles, liquefied the sealed specimen within 0.1 s at any CSR down to 0.0005. With water's modulus 0.001 was
#: not enough: any creep left then costs the whole of p' (u / M, a volumetric strain of 1e-5 at 20 kPa), and on
#: commit 1ae7ae0 the loose specimens of seeds 2 and 3 liquefied within 1.3 cycles at every CSR from 0.002 up, in
#: the lumped fluid and at constant volume alike, and also at CSR 1e-6 (``cyclic_triaxial.py --state loose --seed 2
#: --csr 1e-6 --fluid-modulus 2.2e9 --mode auto``). Settled to 1e-4 (up to a few hundred thousand more steps) the
#: same specimens hold that load for 20 cycles.
SETTLE_UNBALANCED = 1e-4
SETTLE_STEPS = 2000000
DA_LIQUEFIED = 0.05        #: double-amplitude axial strain at liquefaction


def wave(shape, phase):
    """The load's shape at *phase* (cycles since the start): sin(2 pi phase), or a triangle of the same peaks
    and zeros."""
    if shape == 'sine':
        return math.sin(2.0 * math.pi * phase)
    x = phase - math.floor(phase)
    return 4.0 * x if x < 0.25 else 2.0 - 4.0 * x if x < 0.75 else 4.0 * x - 4.0


def parser():
    ap = argparse.ArgumentParser(prog='cyclic_triaxial.py', description='Stress-controlled cyclic undrained '
                                 'triaxial test (msflow.cyclic).')
    ap.add_argument('--state', choices=STATES, default='loose')
    ap.add_argument('--csr', type=float, default=0.2, help='cyclic stress ratio q_cyc / (2 sigma3\') (default 0.2)')
    ap.add_argument('--frequency', type=float, default=5.0, help='load frequency [Hz] (default 5)')
    ap.add_argument('--shape', choices=('sine', 'triangle'), default='sine')
    ap.add_argument('--max-cycles', type=float, default=100, help='stop here if not liquefied (default 100)')
    ap.add_argument('--stop-after', type=float, default=None, metavar='CYCLES',
                    help='stop this many cycles after the first liquefaction criterion is met, even if the other is '
                         'not (default: run until both are, or to --max-cycles)')
    ap.add_argument('--rows', type=int, default=40, help='history rows per cycle (default 40)')
    ap.add_argument('--vtk-cycles', default='', help='cycles after which to write VTK, e.g. 1,5,10 (default none)')
    ap.add_argument('--out', default=None)
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--cell', choices=('cylinder', 'box'), default='cylinder')
    ap.add_argument('--specimen', default=None, help='a specimen.yade.gz of the same state')
    ap.add_argument('--mode', choices=triaxial.FLUID_MODES + ('constant-volume',), default='coupled',
                    help='the fluid engine\'s mode, or constant-volume (no fluid: the dry emulation)')
    ap.add_argument('--fluid-modulus', type=float, default=PAPER_FLUID_MODULUS)
    ap.add_argument('--permeability', type=float, default=PAPER_PERMEABILITY)
    ap.add_argument('--lateral-friction', type=float, default=0.0)
    ap.add_argument('--every', type=int, default=0)
    triaxial_options.add_fluid_options(ap)
    ap.add_argument('--no-plots', action='store_true')
    ap.add_argument('--interactive', action='store_true')
    ap.add_argument('--no-colour', dest='colour', action='store_false')
    ap.add_argument('--quick', action='store_true', help='one cycle, a smoke test')
    return ap


def _check(args):
    for name in ('csr', 'frequency', 'max_cycles', 'fluid_modulus'):
        v = getattr(args, name)
        if not (math.isfinite(v) and v > 0):
            raise ValueError('--%s: must be a positive number, got %r' % (name.replace('_', '-'), v))
    if args.csr >= 0.5:
        raise ValueError('--csr: %g would pull the total axial stress to zero or below at the extension peak '
                         '(sigma3 - 2 CSR sigma3); the largest is below 0.5' % args.csr)
    if args.stop_after is not None and not (math.isfinite(args.stop_after) and args.stop_after >= 0):
        raise ValueError('--stop-after: a number of cycles >= 0, got %r' % args.stop_after)
    if args.rows < 8:
        raise ValueError('--rows: at least 8 rows per cycle, to see the peaks')
    if not (math.isfinite(args.permeability) and args.permeability >= 0):
        raise ValueError('--permeability: must be >= 0, got %r' % args.permeability)
    try:
        args.vtk_at = sorted(float(x) for x in args.vtk_cycles.split(',') if x.strip())
    except ValueError:
        raise ValueError('--vtk-cycles: comma-separated numbers of cycles, got %r' % args.vtk_cycles)
    triaxial_options.check_fluid(args)
    if args.quick:
        args.max_cycles = 1


class Cycles(object):
    """Per cycle: the peak r_u, the double-amplitude axial strain, the largest inertia number and the deviator
    the platen achieved (its first harmonic, :func:`msflow.resistance.harmonic`, over the load shape's, *shape_harmonic*: the
    amplitude of the load that the deviator follows)."""

    def __init__(self, confining, diameter, density, shape_harmonic=1.0):
        self.confining, self.diameter, self.density = confining, diameter, density
        self.shape_harmonic = shape_harmonic
        self.rows, self.current, self.last = [], None, None

    def add(self, row, cycle):
        k = int(math.floor(cycle))
        if self.current is None or k != self.current['cycle']:
            if self.current is not None:
                self._close()
            self.current = {'cycle': k, 'ru_max': -math.inf, 'ea_min': math.inf, 'ea_max': -math.inf, 'inertia': 0.0,
                            'q_min': math.inf, 'q_max': -math.inf, 'phases': [], 'q': []}
        c = self.current
        c['phases'].append(cycle)
        c['q'].append(row['deviator_stress'])
        c['q_min'], c['q_max'] = min(c['q_min'], row['deviator_stress']), max(c['q_max'], row['deviator_stress'])
        c['ru_max'] = max(c['ru_max'], row['pore_pressure'] / self.confining)
        c['ea_min'], c['ea_max'] = min(c['ea_min'], row['axial_strain']), max(c['ea_max'], row['axial_strain'])
        if self.last is not None and row['time'] > self.last['time']:
            rate = abs(row['axial_strain'] - self.last['axial_strain']) / (row['time'] - self.last['time'])
            p = max(row['mean_effective_stress'], 1e-3 * self.confining)
            c['inertia'] = max(c['inertia'], rate * self.diameter * math.sqrt(self.density / p))
        self.last = row

    def _close(self):
        c = self.current
        # a cycle's first harmonic needs the whole cycle: a cut last cycle has none
        whole = len(c['phases']) >= 8 and c['phases'][-1] - c['phases'][0] > 0.9
        c['q_amplitude'], c['q_lag'] = resistance.harmonic(c['phases'], c['q']) if whole else (None, None)
        if c['q_amplitude'] is not None:
            c['q_amplitude'] /= self.shape_harmonic
        del c['phases'], c['q']
        self.rows.append(c)

    def double_amplitude(self):
        c = self.current
        return c['ea_max'] - c['ea_min'] if c else 0.0

    def all(self):
        """Every cycle's row, the current one closed."""
        if self.current is not None:
            self._close()
            self.current = None
        return self.rows


class Run(triaxial.Run):
    """One cyclic test in the current YADE scene (the monotonic test's recording, another loading)."""

    def __init__(self, args):
        triaxial.Run.__init__(self, args.state, args)
        self.q_cyc = args.csr * 2.0 * self.confining
        self.liquefied = {'ru': None, 'double_amplitude': None}
        self.cycles = Cycles(self.confining, 2.0 * float(np.mean([O.bodies[i].shape.radius for i in self.ids])),
                             specimens.BALL_DENSITY, resistance.SHAPE_HARMONIC[args.shape])

    def after_friction_change(self):
        """Settle the dry specimen again at sigma3 once its lateral wall has lost the preparation's friction, and
        until it has stopped creeping (:data:`SETTLE_UNBALANCED`); save it as ``specimen_settled.yade.gz``. The
        strains count from here and the summary's ``resettled`` has the steps and the void ratio."""
        p = dict(specimens.DEFAULTS, **self.spec.params)
        steps, ok = specimens.run_until(self.cell, p['tol_stress'], SETTLE_UNBALANCED, SETTLE_STEPS)
        self.cell.set_reference()
        self.resettled = {'steps': steps, 'converged': ok, 'unbalanced_force': SETTLE_UNBALANCED,
                          'e0_cell': specimens.void_ratio_cell(self.cell, self.ids),
                          'e0_inner': specimens.void_ratio_inner(self.cell, self.ids, self.spec.inner_margin)}
        if not ok:
            print('WARNING: the specimen did not settle within %d steps after the lateral friction changed' % steps,
                  flush=True)
        specimens.save(self.spec, os.path.join(self.out, 'specimen_settled.yade.gz'))

    def phase(self, t=None):
        return ((O.time if t is None else t) - self.load_time) * self.args.frequency

    def load(self):
        self.load_time = O.time
        a = self.args

        def q(t):
            return self.q_cyc * wave(a.shape, (t - self.load_time) * a.frequency)
        if a.mode == 'constant-volume':
            # The walls carry the effective stresses only: the platen's goal is the lateral walls' stress plus the
            # deviator (the total stresses differ from them by the same equivalent pore pressure). It cannot pull:
            # once sigma3' < q_cyc the extension peak is cut at zero, and the specimen has liquefied by then.
            cell = self.cell
            self.cell.hold_axial_stress(lambda t: max(cell.lateral_stress() + q(t), 0.0), constant_volume=True)
        else:
            self.cell.hold_axial_stress(lambda t: self.confining + q(t))

    def steps_per_row(self):
        return max(1, int(round(1.0 / (self.args.frequency * self.args.rows * O.dt))))

    def make_progress(self, label):
        return _Progress(label, self)

    def reached_goal(self, row):
        n = self.phase(row['time'])
        self.cycles.add(row, n)
        if self.liquefied['ru'] is None and row['pore_pressure'] >= RU_LIQUEFIED * self.confining:
            self.liquefied['ru'] = n
        if self.liquefied['double_amplitude'] is None and self.cycles.double_amplitude() >= DA_LIQUEFIED:
            self.liquefied['double_amplitude'] = n
        while self.args.vtk_at and n >= self.args.vtk_at[0]:
            self.write_vtk('cycle%g' % self.args.vtk_at.pop(0))
        met = [v for v in self.liquefied.values() if v is not None]
        after = self.args.stop_after
        return (len(met) == len(self.liquefied) or n >= self.args.max_cycles - 1e-9
                or (after is not None and bool(met) and n >= min(met) + after))

    def finish(self):
        h = self.history
        cycles = self.cycles.all()
        with open(os.path.join(self.out, 'cycles.csv'), 'w', newline='') as f:
            w = csv.writer(f)
            w.writerow(['cycle', 'ru_max', 'double_amplitude_strain', 'inertia_number_max', 'q_max', 'q_min',
                        'q_amplitude', 'q_lag_cycles'])
            for c in cycles:
                w.writerow([c['cycle'], '%.6g' % c['ru_max'], '%.6g' % (c['ea_max'] - c['ea_min']), '%.4g' % c['inertia'],
                            '%.6g' % c['q_max'], '%.6g' % c['q_min'], _g(c['q_amplitude']), _g(c['q_lag'])])
        final = dict(h.rows[-1])
        inertia = [c['inertia'] for c in cycles if c['inertia'] > 0]
        met = [v for v in self.liquefied.values() if v is not None]
        first = min(met) if met else None
        lags = [c['q_lag'] for c in cycles if c['q_lag'] is not None]
        a = self.args
        self.summary = {
            'state': self.state, 'cell': self.cell.kind, 'seed': self.spec.seed, 'mode': a.mode, 'csr': a.csr,
            'q_cyc': self.q_cyc, 'frequency': a.frequency, 'shape': a.shape, 'max_cycles': a.max_cycles,
            'n_balls': self.spec.n_balls, 'e0_cell': self.spec.e0_cell, 'e0_inner': self.spec.e0_inner,
            'confining_stress': self.confining, 'fluid_modulus': a.fluid_modulus, 'permeability': a.permeability,
            'liquefied': all(v is not None for v in self.liquefied.values()),
            'N_L_ru': self.liquefied['ru'], 'N_L_double_amplitude': self.liquefied['double_amplitude'],
            'cycles_run': self.phase(final['time']), 'final': final,
            'inertia_number_first_cycle': cycles[0]['inertia'] if cycles else None,
            # what the platen achieved: the cell's servo can trail a soft specimen, so the CSR is checked here
            'q_amplitude_achieved': resistance.achieved_amplitude(cycles, first),
            'q_lag_cycles': float(np.median(lags)) if lags else None,
            'inertia_number_median': float(np.median(inertia)) if inertia else None,
            'max_abs_terzaghi_residual': float(np.abs(h.column('terzaghi_residual')).max()),
            'wall_time_preparation_s': self.prep_time, 'wall_time_shear_s': self.shear_time,
            'dem_steps': int(final['steps']), 'dem_dt': O.dt, 'resettled': getattr(self, 'resettled', None)}
        if self.fluid is not None:
            self.summary.update(engine_mode=self.fluid.chosenMode, engine_every=self.fluid.chosenEvery,
                                engine_extra=getattr(a, 'engine_extra', {}))
        output.write_summary(os.path.join(self.out, 'summary.json'), self.summary)
        if not a.no_plots:
            self.plot()
        return self.summary

    def plot(self):
        h = output.read_history(os.path.join(self.out, 'history.csv'))
        e0 = (getattr(self, 'resettled', None) or {}).get('e0_cell', self.spec.e0_cell)
        name = '%s, CSR %.2f (e0 %.2f)' % (self.state, self.args.csr, e0)
        plots.stress_path([(name, h)], os.path.join(self.out, 'butterfly.png'), title='effective stress path')
        plots.deviator([(name, h)], os.path.join(self.out, 'loops.png'))
        cycles_plot(h, self.phase(h['time']), self.confining, self.liquefied, os.path.join(self.out, 'cycles.png'),
                    name)

    def report(self):
        s = self.summary
        nl = ('liquefied: r_u %.2f at cycle %.2f, DA 5 %% at cycle %.2f' % (RU_LIQUEFIED, s['N_L_ru'],
              s['N_L_double_amplitude']) if s['liquefied'] else
              'not liquefied in %.1f cycles (r_u reached 0.95: %s; DA 5 %%: %s)'
              % (s['cycles_run'], _cycle(s['N_L_ru']), _cycle(s['N_L_double_amplitude'])))
        if s['q_amplitude_achieved'] is None:  # no whole cycle was run: nothing to judge the platen by
            amplitude, warn = 'q amplitude not measured (no whole cycle)', ''
        else:
            achieved = s['q_amplitude_achieved'] / s['q_cyc']
            amplitude = 'q amplitude %.0f %% of q_cyc' % (100 * achieved)
            warn = ('' if abs(achieved - 1.0) <= 0.1 else '\nWARNING: the deviator reached %.0f %% of q_cyc (median '
                    'first harmonic of the cycles before liquefaction): the platen did not follow the load, so the CSR '
                    'applied is not the one asked' % (100 * achieved))
        e0 = (s['resettled'] or {}).get('e0_cell', s['e0_cell'])
        return ('%s CSR %.3g done: e0 %.3f, %d balls, %s; %s; inertia number %.2g (first '
                'cycle) .. %.2g (median); %d steps in %.0f s; results in %s%s'
                % (self.state, s['csr'], e0, s['n_balls'], nl, amplitude,
                   s['inertia_number_first_cycle'] or 0, s['inertia_number_median'] or 0, s['dem_steps'],
                   s['wall_time_shear_s'], self.out, warn))


def _g(x):
    return '' if x is None else '%.6g' % x


def _cycle(n):
    return 'no' if n is None else 'cycle %.2f' % n


class _Progress(object):
    """One line per cycle: r_u, q, the axial strain and its double amplitude."""

    def __init__(self, label, run):
        self.label, self.run, self.next, self.start = label, run, 1.0, time.time()

    def update(self, row, force=False):
        n = self.run.phase(row['time'])
        if n < self.next and not force:
            return
        while self.next <= n:
            self.next += 1.0
        print('%s  cycle %6.2f  r_u %5.2f  q %7.2f kPa  p\' %7.2f kPa  axial strain %6.2f %%  DA %5.2f %%  '
              'elapsed %5.0f s' % (self.label, n, row['pore_pressure'] / self.run.confining,
                                  row['deviator_stress'] / 1e3, row['mean_effective_stress'] / 1e3,
                                  100 * row['axial_strain'], 100 * self.run.cycles.double_amplitude(),
                                  time.time() - self.start), flush=True)


def cycles_plot(h, n, confining, liquefied, path, title):
    """r_u and the axial strain against the number of cycles, with the liquefaction points."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    a1.plot(n, h['pore_pressure'] / confining, 'b-')
    a1.axhline(RU_LIQUEFIED, color='k', ls=':', lw=0.8)
    a1.set_ylabel('r_u = u / sigma3\'')
    a2.plot(n, 100 * h['axial_strain'], 'r-')
    a2.set_ylabel('axial strain [%]')
    a2.set_xlabel('cycles')
    for ax, key in ((a1, 'ru'), (a2, 'double_amplitude')):
        if liquefied[key] is not None:
            ax.axvline(liquefied[key], color='g', ls='--', lw=0.8)
    a1.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    """Parse *argv* (default ``sys.argv[1:]``), run the test and return its :class:`Run`."""
    args = triaxial.parse(parser(), argv, _check)
    args.out = args.out or os.path.join('results', 'cyclic_%s_csr%g' % (args.state, args.csr))
    args.psd, args.rRelFuzz, args.vtk = None, 0.0, 1.0 if args.vtk_at else 0.0
    run = Run(args)
    run.start()
    run.finish_when_done = args.interactive
    if not args.interactive:
        run.run_to_end()
        print(run.report(), flush=True)
    return run
