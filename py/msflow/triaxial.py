"""The reference paper's undrained (CU) triaxial test, as a user runs it::

    yade -n -x scripts/triaxial_loose.py [--out DIR] [--seed 1] [--cell cylinder] [--mode coupled] ...

A specimen is prepared (:func:`msflow.specimen.prepare`, or loaded with ``--specimen``), the pore fluid is
added (:class:`msflow.MeasurementSphereFlowEngine`, closed boundaries) and the top platen moves down at
``--velocity`` while the cell holds the total lateral stress, to ``--strain`` axial strain.

``--mode`` chooses what models the pore fluid: the engine's modes ``coupled`` (the paper's method, the
default), ``undrained``, ``lumped`` and ``auto``; or no fluid at all: ``dry`` (drained: lateral stress held)
and ``constant-volume`` (the cell keeps its volume: the standard dry emulation of an undrained test; the pore
pressure reported is then the equivalent one, confining stress minus the lateral wall stress).

The options and their checks are in :mod:`msflow.triaxial_options`.

Writes to ``--out`` (default ``results/<state>``): history.csv, summary.json, contacts_final.csv, figures
(stress_path.png, pore_pressure.png, deviator.png, terzaghi.png, contact_network.png), vtk/balls_*.vtk and
specimen.yade.gz (the consolidated specimen, reusable with ``--specimen``).

Run by ``yade`` without ``-x``, the scene stays alive at the prompt after the run (``--interactive``: paused
before the shear, for ``O.run()``); :mod:`msflow.triaxial_session` feeds :mod:`yade.plot` and colours the
balls by pore pressure in the 3D view, and a PyRunner labelled ``recorder`` writes the history as the scene
runs.

Walls: the platens have the paper's friction 0.6; the lateral wall is frictionless by default
(``--lateral-friction``), standing for a membrane: with the paper's 0.6 on rigid lateral walls the side walls
carry most of the axial load by friction and the loose specimen dilates (doc/validation.md).
"""
import math
import os
import time

import numpy as np
from yade import O
from yade.wrapper import NewtonIntegrator, PyRunner

from . import runners
from . import specimen as specimens
from . import stress
from . import triaxial_options as options
from . import triaxial_output as output
from . import triaxial_plots as plots
from . import triaxial_session as session
from . import vtk_output
from .triaxial_options import DRY_MODES, FLUID_MODES, grading_of, parse, parser, preparation_of  # noqa: F401

#: The paper's results (its text and Figs. 5-7), for the summary and doc/validation.md.
PAPER = {'loose': {'final_p_eff': 5e3, 'max_contact_force': 2.6},
         'dense': {'final_p_eff': 130e3, 'max_contact_force': 87.7}}


def _add_fluid(args):
    from .engine import MeasurementSphereFlowEngine
    fluid = MeasurementSphereFlowEngine(mode=args.mode, fluidModulus=args.fluid_modulus,
                                        permeability=args.permeability, every=args.every, label='fluid',
                                        forceModel=args.force_model, cavitationPressure=args.cavitation_pressure,
                                        backPressure=args.back_pressure, **getattr(args, 'engine_extra', {}))
    engines = list(O.engines)
    engines.insert([k for k, e in enumerate(engines) if isinstance(e, NewtonIntegrator)][0], fluid)
    O.engines = engines
    return fluid


def _contact_segments(ball_ids):
    """End points and normal force of every real contact (ball centre to ball centre, or to the contact
    point on a wall)."""
    ball = set(ball_ids)
    out = []
    for i in O.interactions:
        if not i.isReal:
            continue
        fn = i.phys.normalForce.norm()
        a, b = i.id1 in ball, i.id2 in ball
        if a and b:
            p, q = O.bodies[i.id1].state.pos, O.bodies[i.id2].state.pos
        elif a or b:
            p, q = O.bodies[i.id1 if a else i.id2].state.pos, i.geom.contactPoint
        else:
            continue
        out.append((p[0], p[1], p[2], q[0], q[1], q[2], fn, not (a and b)))
    return out


class Run(object):
    """One triaxial test in the current YADE scene; :meth:`shear` runs it, :meth:`finish` writes it."""

    def __init__(self, state, args):
        self.state, self.args = state, args
        self.out = args.out or os.path.join('results', state)
        output.make_dirs(self.out)
        t0 = time.time()
        if args.specimen:
            self.spec = specimens.load(args.specimen)
            if self.spec.state != state:
                raise ValueError('--specimen: %s holds a %s specimen, not a %s one' % (args.specimen, self.spec.state, state))
        else:
            self.spec = specimens.prepare(args.cell, state, seed=args.seed, **preparation_of(args))
            specimens.save(self.spec, os.path.join(self.out, 'specimen.yade.gz'))  # reusable with --specimen
        self.prep_time = time.time() - t0
        self.cell, self.ids = self.spec.cell, self.spec.ball_ids
        if args.lateral_friction != specimens.FRICTION:
            specimens.set_lateral_friction(self.cell, args.lateral_friction)
            self.after_friction_change()
        self.confining = self.cell.target
        self.fluid = _add_fluid(args) if args.mode in FLUID_MODES else None
        if self.fluid is not None:
            self.fluid.verbose = True
            self.cell.fluid_servo()  # the cell's servo counts the fluid's spring (msflow.wall_servo)
        self.history = output.History(os.path.join(self.out, 'history.csv'))
        self.vtk_files = []
        self.in_session = not session.exits_after_script()
        self.finish_when_done = False  # True: the recorder writes the results (O.run() at the prompt ran the test)
        self.colour_balls = args.colour and session.has_display()

    def after_friction_change(self):
        """Called once the lateral wall has its test friction, before the fluid: nothing here, the monotonic
        test shears at once (the platen's speed holds the packing as it adjusts; doc/validation.md was measured
        so). :mod:`msflow.cyclic` settles the specimen again."""

    # -- measuring -----------------------------------------------------------------------------------
    def row(self, steps_done=0):
        """The history row of the scene now; *steps_done*: steps complete but not yet in ``O.iter``."""
        cell = self.cell
        ea, ev = cell.strains()
        walls = cell.wall_stresses()  # one read of the walls: axial, lateral, top, bottom
        sa, sl, top, bottom = walls['axial'], walls['lateral'], walls['top'], walls['bottom']
        lw = stress.love_weber(cell.volume(), self.ids)
        lateral_axes = [k for k in range(3) if k != cell.axis]
        s_eff_a = float(lw[cell.axis, cell.axis])
        s_eff_l = float(np.mean([lw[k, k] for k in lateral_axes]))
        p_eff = stress.mean_stress(lw)
        if self.fluid is not None:
            u = self.fluid.meanPressure()
        elif self.args.mode == 'constant-volume':
            u = self.confining - sl  # the equivalent pore pressure of a constant-volume test
        else:
            u = 0.0
        pore = {i: self.fluid.wallForce(i) for i in cell.wall_ids} if self.fluid is not None else None
        p_boundary = stress.boundary_mean_stress(cell, self.ids, pore)
        if self.args.mode == 'constant-volume':  # walls carry only effective stress; total = effective + u_eq
            sa, sl, top, bottom, p_boundary = sa + u, sl + u, top + u, bottom + u, p_boundary + u
        p_tot = (sa + 2.0 * sl) / 3.0
        return {'axial_strain': ea, 'deviator_stress': sa - sl, 'mean_total_stress': p_tot,
                'mean_effective_stress': p_eff, 'pore_pressure': u, 'volumetric_strain': ev,
                'max_contact_force': stress.max_normal_force(self.ids),
                'coordination_number': stress.coordination_number(self.ids),
                'axial_total_stress': sa, 'lateral_total_stress': sl, 'top_stress': top, 'bottom_stress': bottom,
                'axial_effective_stress': s_eff_a, 'lateral_effective_stress': s_eff_l,
                'boundary_mean_stress': p_boundary, 'terzaghi_residual': (p_boundary - p_eff - u) / self.confining,
                'time': O.time + steps_done * O.dt, 'steps': O.iter + steps_done - self.start_iter,
                'wall_time': time.time() - self.start_wall}

    def write_vtk(self, tag):
        pos = np.array([tuple(O.bodies[i].state.pos) for i in self.ids])
        disp = np.array([tuple(O.bodies[i].state.displ()) for i in self.ids])
        radii = np.array([O.bodies[i].shape.radius for i in self.ids])
        fields = {'displacement': disp}
        if self.fluid is not None:
            fields['pore_pressure'] = self.fluid.pressures()[self.ids]
        path = os.path.join(self.out, 'vtk', 'balls_%s.vtk' % tag)
        vtk_output.write_balls(path, pos, radii, fields)
        self.vtk_files.append(path)

    # -- running -------------------------------------------------------------------------------------
    def start(self):
        """Start the shear and record its first row. From then on a :yref:`PyRunner` labelled ``recorder``, last
        in ``O.engines``, records a row every ``--record`` of axial strain and pauses the scene at ``--strain``:
        ``O.run()`` runs the test, in a script (:meth:`run_to_end`) or at the YADE prompt."""
        args = self.args
        self.load()
        O.run(1, True)  # a loaded scene has no forces until it steps; the first row needs them
        self.start_iter, self.start_wall, self.start_time = O.iter, time.time(), O.time
        steps_per_row = self.steps_per_row()
        self.progress = self.make_progress('%s %s seed %d (%s)' % (self.state, self.cell.kind, self.spec.seed,
                                                                   args.mode))
        self.done, self.summary, self.next_vtk, self.error = False, None, 0.0, None
        session.plot_setup()
        first = self.row()
        self._keep(first)
        self.progress.update(first, force=True)
        if args.vtk > 0:
            self.write_vtk('%04d' % 0)
            self.next_vtk = args.vtk
        global current
        current = self
        self.recorder = PyRunner(command=runners.command(self, runners.new_key('recorder'), 'record'),
                                 iterPeriod=steps_per_row, iterLast=O.iter - 1, nDone=1, label='recorder')
        # iterLast: it runs inside the step that O.iter counts after it; nDone 1: a PeriodicEngine that never
        # ran takes its first check as its start
        O.engines = list(O.engines) + [self.recorder]

    # The loading, and when it is done: the monotonic shear here; msflow.cyclic overrides these.
    def load(self):
        """Start the loading: the top platen moves down at --velocity."""
        self.cell.start_shear(self.args.velocity, constant_volume=(self.args.mode == 'constant-volume'))

    def steps_per_row(self):
        return max(1, int(math.ceil(self.args.record * self.cell.ref_height / (self.args.velocity * O.dt))))

    def make_progress(self, label):
        return output.Progress(self.args.strain, self.args.progress, label)

    def reached_goal(self, row):
        return row['axial_strain'] >= self.args.strain

    def _keep(self, row):
        self.history.add(row)
        session.plot_row(row)
        if self.fluid is not None and self.colour_balls:
            session.colour_balls(self.fluid, self.ids, self.confining)

    def record(self):
        """The recorder's command: one history row, progress, VTK; at the goal strain the scene pauses (and,
        in a session, the results are written). An error pauses the scene too and is kept in :attr:`error`
        (YADE would only say "PyRunner error.")."""
        if self.done:
            return
        try:
            self._record()
        except Exception as err:
            self.done, self.error = True, err
            O.pause()
            print('triaxial: the run stopped: %s: %s' % (type(err).__name__, err), flush=True)

    def _record(self):
        row = self.row(steps_done=1)  # the recorder runs last in its step, before O.iter counts the step
        self._keep(row)
        self.progress.update(row)
        if self.args.vtk > 0 and row['axial_strain'] >= self.next_vtk - 1e-12:
            self.write_vtk('%04d' % int(round(1000 * row['axial_strain'])))
            self.next_vtk += self.args.vtk
        if self.reached_goal(row):
            self.done = True
            self.progress.update(row, force=True)
            self.shear_time = time.time() - self.start_wall
            if self.finish_when_done:
                # Before the pause: O.wait() at the prompt returns as soon as the loop is told to stop, while
                # this step (and so results written after the pause) may still be running.
                self.finish()
                print(self.report(), flush=True)
            O.pause()

    def run_to_end(self):
        """Run the scene until the recorder pauses it at the goal strain, then write the results."""
        O.run()
        try:
            O.wait()
        except RuntimeError as err:  # an engine failed; YADE's message is only "PyRunner error."
            cause = getattr(self.fluid, 'lastError', None)
            raise (cause or err) from err
        if self.error is not None:
            raise self.error
        if not self.done:
            raise RuntimeError('triaxial: the scene stopped at axial strain %.4g before the end of the test'
                               % self.history.rows[-1]['axial_strain'])
        return self.finish()

    def finish(self):
        args, h = self.args, self.history
        segments = _contact_segments(self.ids)
        output.write_contacts(os.path.join(self.out, 'contacts_final.csv'), segments)
        if args.vtk > 0:
            self.write_vtk('final')
        final = dict(h.rows[-1])
        u = h.column('pore_pressure')
        ea = h.column('axial_strain')
        steps = final['steps']
        summary = {
            'state': self.state, 'cell': self.cell.kind, 'seed': self.spec.seed, 'mode': args.mode,
            'n_balls': self.spec.n_balls, 'e0_cell': self.spec.e0_cell, 'e0_inner': self.spec.e0_inner,
            'confining_stress': self.confining, 'velocity': args.velocity, 'strain_goal': args.strain,
            'lateral_friction': args.lateral_friction, 'platen_friction': specimens.FRICTION,
            'fluid_modulus': args.fluid_modulus, 'permeability': args.permeability,
            'final': final, 'peak_pore_pressure': float(u.max()),
            'pore_pressure_at_2_percent': output.value_at({'axial_strain': ea, 'u': u}, 0.02, 'u'),
            'min_pore_pressure_after_2_percent': float(u[ea >= 0.02].min()) if (ea >= 0.02).any() else None,
            'max_abs_terzaghi_residual': float(np.abs(h.column('terzaghi_residual')).max()),
            'wall_time_preparation_s': self.prep_time, 'wall_time_shear_s': self.shear_time,
            'dem_steps': int(steps), 'dem_dt': O.dt,
            'us_per_ball_step': 1e6 * self.shear_time / max(1, steps) / self.spec.n_balls,
            'preparation': self.spec.params.get('targeting'), 'preparation_timings': self.spec.timings,
            'paper': PAPER.get(self.state, {}), 'vtk_files': [os.path.basename(p) for p in self.vtk_files],
            'pore_pressure_definition': ('equivalent: confining - lateral wall stress' if args.mode == 'constant-volume'
                                         else 'mean of the measurement spheres' if self.fluid is not None else 'none'),
        }
        if self.fluid is not None:
            summary.update(engine_mode=self.fluid.chosenMode, engine_every=self.fluid.chosenEvery,
                           engine_drainage_number=self.fluid.drainageNumber, engine_updates=self.fluid.updates,
                           engine_timers=self.fluid.timers(), engine_extra=getattr(args, 'engine_extra', {}))
        output.write_summary(os.path.join(self.out, 'summary.json'), summary)
        if not args.no_plots:
            self.plot()
        self.summary = summary
        return summary

    def report(self):
        """One line: the test's final state, its cost and where its results are."""
        s, f = self.summary, self.summary['final']
        return ('%s done: e0 %.3f, %d balls, final u %.2f kPa, p\' %.2f kPa, q %.2f kPa, max contact force %.3g N, '
                '%d steps in %.0f s (+%.0f s preparation); results in %s'
                % (self.state, s['e0_cell'], s['n_balls'], f['pore_pressure'] / 1e3, f['mean_effective_stress'] / 1e3,
                   f['deviator_stress'] / 1e3, f['max_contact_force'], s['dem_steps'], s['wall_time_shear_s'],
                   s['wall_time_preparation_s'], self.out))

    def plot(self):
        h = output.read_history(os.path.join(self.out, 'history.csv'))
        name = '%s (%s, e0 %.2f)' % (self.state, self.args.mode, self.spec.e0_cell)
        plots.stress_path([(name, h)], os.path.join(self.out, 'stress_path.png'))
        plots.pore_pressure([(name, h)], os.path.join(self.out, 'pore_pressure.png'), confining=self.confining)
        plots.deviator([(name, h)], os.path.join(self.out, 'deviator.png'))
        plots.terzaghi(h, os.path.join(self.out, 'terzaghi.png'), self.confining)
        plots.contact_network(output.read_contacts(os.path.join(self.out, 'contacts_final.csv')),
                              os.path.join(self.out, 'contact_network.png'),
                              title='%s, %.0f %% axial strain' % (self.state, 100 * h['axial_strain'][-1]))


#: The last run started, for the prompt (its ``recorder`` reaches it through :mod:`msflow.runners`).
current = None


def main(state, argv=None):
    """Parse *argv* (default ``sys.argv[1:]``), run the test and return its :class:`Run` (``run.summary``).

    Under ``yade -x`` (or plain Python) the test runs to the end. Under ``yade`` without ``-x`` it runs to
    the end and leaves the scene alive at the prompt; with ``--interactive`` it stops after building the
    scene, paused, and ``O.run()`` at the prompt runs the test. Either way the session prints what to type."""
    args = parse(parser(state), argv, options.check)
    run = Run(state, args)
    run.start()
    run.finish_when_done = args.interactive
    if not args.interactive:
        run.run_to_end()
        print(run.report(), flush=True)
    if run.in_session:
        print(session.hints(run, paused=args.interactive), flush=True)
    return run
