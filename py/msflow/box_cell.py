"""The box cell: six walls driven by YADE's :yref:`TriaxialStressController`, or by msflow's servo
(:mod:`msflow.wall_servo`) that counts the pore fluid's spring (:meth:`BoxCell.fluid_servo`).

Conventions: :mod:`msflow.cell`.
"""
import math

import numpy as np
from yade import O, Vector3, utils
from yade.wrapper import NewtonIntegrator, PyRunner, TranslationEngine, TriaxialStressController

from . import wall_servo
from .cell import Cell, _face


def faces(walls):
    """A box's inner faces (lo, hi) [m] from its six wall ids in aabbWalls order (x-, x+, y-, y+, z-, z+)."""
    return (np.array([_face(walls[0], 0, +1), _face(walls[2], 1, +1), _face(walls[4], 2, +1)]),
            np.array([_face(walls[1], 0, -1), _face(walls[3], 1, -1), _face(walls[5], 2, -1)]))


class BoxCell(Cell):
    """Box cell: six :yref:`Box` walls from :yref:`yade.utils.aabbWalls` driven by a
    :yref:`TriaxialStressController` (label ``<label>``).

    :param float side: inner width along x and z [m]; the default makes the volume equal to the
        cylinder of diameter 0.05 m: ``side**2 = pi*0.025**2``.
    :param float height: inner height along y [m].
    :param float scale: initial size / final size (>1 leaves room for a loose cloud of balls).
    :param int material: id of the wall material.
    """
    kind = 'box'
    lateral_keys = ('x', 'z')

    def __init__(self, side=0.025 * math.sqrt(math.pi), height=0.1, scale=1.0, material=-1,
                 thickness=0.002, label='boxcell', build=True):
        Cell.__init__(self, label)
        self.thickness = thickness
        if build:
            lo = Vector3(-0.5 * side * scale, 0.0, -0.5 * side * scale)
            hi = Vector3(0.5 * side * scale, height * scale, 0.5 * side * scale)
            walls = utils.aabbWalls([lo, hi], thickness=thickness, material=material)
            for w in walls:
                w.shape.color = (0.6, 0.6, 0.6)
                w.shape.wire = True
            self.wall_ids = list(O.bodies.append(walls))
            # aabbWalls order: x-, x+, y-, y+, z-, z+
            self.bottom_id, self.top_id = self.wall_ids[2], self.wall_ids[3]

    def engines(self, target, max_vel=0.5, stress_damping=0.25):
        """Return the engines holding *target* [Pa] isotropically (add them before NewtonIntegrator)."""
        self.target = target
        w = self.wall_ids
        tsc = TriaxialStressController(
            wall_left_id=w[0], wall_right_id=w[1], wall_bottom_id=w[2], wall_top_id=w[3],
            wall_back_id=w[4], wall_front_id=w[5], thickness=self.thickness,
            stressMask=7, goal1=-target, goal2=-target, goal3=-target, internalCompaction=False,
            max_vel=max_vel, stressDamping=stress_damping, label=self.label)
        return [tsc]

    def controller(self):
        """The :yref:`TriaxialStressController` of this cell."""
        return [e for e in O.engines if e.label == self.label][0]

    _FLAGS = ('wall_left_activated', 'wall_right_activated', 'wall_bottom_activated', 'wall_top_activated',
              'wall_back_activated', 'wall_front_activated')

    def fluid_servo(self, gain=1.0, measured=True):
        """Let msflow's servo (:mod:`msflow.wall_servo`, a :yref:`PyRunner` labelled ``<label>_servo`` right after
        the controller, every step) move the walls that the :yref:`TriaxialStressController` moved, solving them
        and the pore fluid's spring together. The controller stays in O.engines as the settings and the
        instrument: its goal1..3, stressMask and max_vel are read at every step, as it reads them; its walls are
        deactivated (it then holds them still, and the servo, after it, sets their speeds). A wall is taken out of
        the servo's hands by setting ``servoed[k]`` False (k in aabbWalls order: x-, x+, y-, y+, z-, z+).

        Why not correct the controller's speeds: YADE 2023.02a's controller divides the force error by the
        contacts' stiffness alone and keeps its own memory of its last moves (``previousTranslation``, not
        readable from Python), so speeds corrected after it would be undone by it at the next step.

        *gain*: the part of the walls' correction (:func:`msflow.wall_servo.displacements`) made per step. 1, the
        whole of it, held the loose box's side walls within 3.2 % of 20 kPa through 10,000 steps of undrained
        shear at water's modulus and within 1.7 % at the paper's (scripts/stability_checks.py; 0.25, the cylinder's
        gain 1 every 4 steps, trailed by 12 % and 6 % with the cell's spring): the
        specimen behind the walls is softer than their contacts, so a whole correction still falls short and
        does not overshoot.

        *measured*: count the walls' own fluid springs as the engine measures them within a step
        (MeasurementSphereFlowEngine.wallSpring; :mod:`msflow.wall_servo` says why), where it can; False: the
        cell's spring M A_w A_j / V always, as before (scripts/stability_checks.py --column compares the two)."""
        label = self.label + '_servo'
        if any(e.label == label for e in O.engines):
            return
        tsc = self.controller()
        self.servoed = [bool(getattr(tsc, f)) for f in self._FLAGS]
        for f in self._FLAGS:
            setattr(tsc, f, False)
        self.servo_gain, self.measured_spring = gain, measured
        self._tsc, self._calls = tsc, 0  # (a scene loaded again gets fresh contact stiffnesses)
        engines = list(O.engines)
        k = [j for j, e in enumerate(engines) if e is tsc or e.label == self.label][0]
        engines.insert(k + 1, PyRunner(command=self._command('box_servo'), iterPeriod=1, label=label))
        O.engines = engines

    def hold_axial_stress(self, goal, constant_volume=False):
        # The cylinder's servo reads axial_goal itself; the box's servo follows the controller's goal2, set from
        # it every step just before the servo.
        Cell.hold_axial_stress(self, goal, constant_volume)
        self.fluid_servo()
        tsc = self._controller()
        tsc.stressMask = 2 if constant_volume else 7
        if constant_volume:  # the side walls follow the volume, kinematically, after the servo has moved the top
            self.servoed = [False] * 6
            self._add_volume_servo(4)
        self.servoed[2], self.servoed[3] = False, True  # bottom still, top stress-controlled
        label = self.label + '_axial'
        if not any(e.label == label for e in O.engines):
            engines = list(O.engines)
            k = [j for j, e in enumerate(engines) if e.label == self.label + '_servo'][0]
            engines.insert(k, PyRunner(command=self._command('axial_goal_step'), iterPeriod=1, label=label))
            O.engines = engines

    def _add_volume_servo(self, period):
        """The :yref:`PyRunner` labelled ``<label>_volume`` (every *period* steps, before :yref:`NewtonIntegrator`)
        that keeps the cell's current volume with the side walls (:meth:`volume_servo`)."""
        tsc = self._controller()
        tsc.wall_left_activated = tsc.wall_right_activated = False
        tsc.wall_front_activated = tsc.wall_back_activated = False
        self.volume_target, self.period = self.volume(), period
        eng = list(O.engines)
        k = [j for j, e in enumerate(eng) if isinstance(e, NewtonIntegrator)][0]
        eng.insert(k, PyRunner(command=self._command('volume_servo'), iterPeriod=period, initRun=True,
                               label=self.label + '_volume'))
        O.engines = eng

    def axial_goal_step(self):
        """Before the servo, every step: the controller's axial goal from :attr:`axial_goal` (compression
        negative, the controller's convention)."""
        self._controller().goal2 = -self.axial_goal(O.time)

    def _controller(self):
        """The controller, kept between steps (controller() scans O.engines); looked up again after a load."""
        tsc = getattr(self, '_tsc', None)
        if tsc is None or not any(e is tsc for e in O.engines):
            tsc = self._tsc = self.controller()
        return tsc

    def box_servo(self):
        """One step of msflow's servo (see :meth:`fluid_servo`): set the speeds of the walls it moves."""
        tsc = self._controller()
        lo, hi = self._faces()
        size = hi - lo
        area = np.array([size[1] * size[2], size[0] * size[2], size[0] * size[1]])
        goals = (tsc.goal1, tsc.goal2, tsc.goal3)
        walls = [(k, k // 2, -1.0 if k % 2 == 0 else 1.0) for k in range(6) if self.servoed[k]]
        stressed = [(k, axis, out) for k, axis, out in walls if tsc.stressMask & (1 << axis)]
        calls = getattr(self, '_calls', 0)
        if calls % 10 == 0 or len(getattr(self, '_kc', ())) != 6:  # the controller's own refresh interval
            from .servo_check import contactStiffness
            self._kc = [contactStiffness(i) for i in self.wall_ids]
        self._calls = calls + 1
        speed = {}
        if stressed:
            # what the other walls will do to the volume in this step: strain-controlled ones at their rate, the
            # sheared platen at the shear speed (the controller zeroes its velocity before the TranslationEngine)
            ids = [j for j, _, _ in stressed]
            others = sum(area[axis] * 0.5 * goals[axis] * size[axis] for k, axis, _ in walls if k not in ids) * O.dt
            if self.shearing:
                others -= area[1] * self.shear_velocity * O.dt
            v = wall_servo.boxSpeeds(self.wall_ids, size, stressed, [-goals[axis] for _, axis, _ in stressed],
                                     [self._kc[k] for k, _, _ in stressed], self.porosity(), others, self.servo_gain,
                                     tsc.max_vel, getattr(self, 'measured_spring', True))
            speed = {k: float(vk) for (k, _, _), vk in zip(stressed, v)}
        for k, axis, out in walls:
            # strain control: goal is the rate of the axis's strain, compression negative
            v = speed[k] if k in speed else 0.5 * goals[axis] * size[axis]
            vel = Vector3(0, 0, 0)
            vel[axis] = out * v
            O.bodies[self.wall_ids[k]].state.vel = vel

    def start_shear(self, velocity=0.01, constant_volume=False, period=4):
        """Move the top wall down at *velocity* [m/s]; the four side walls keep :attr:`target`
        or, with *constant_volume*, move so that the cell's volume stays at its current value
        (the dry emulation of an undrained test).

        The controller's top and bottom walls are deactivated (it would otherwise reset their
        velocity) and a :yref:`TranslationEngine` labelled ``<label>_shear`` is inserted before
        :yref:`NewtonIntegrator` to drive the top wall.  At constant volume the side walls are
        deactivated too and a :yref:`PyRunner` labelled ``<label>_volume`` (every *period*
        steps) sets their speeds."""
        tsc = self.controller()
        tsc.stressMask = 5
        tsc.goal2 = 0.0
        tsc.wall_top_activated = tsc.wall_bottom_activated = False
        if getattr(self, 'servoed', None):
            self.servoed[2] = self.servoed[3] = False
        eng = list(O.engines)
        k = [j for j, e in enumerate(eng) if isinstance(e, NewtonIntegrator)][0]
        eng.insert(k, TranslationEngine(ids=[self.top_id], translationAxis=(0, -1, 0),
                                        velocity=velocity, label=self.label + '_shear'))
        O.engines = eng
        if constant_volume:
            if getattr(self, 'servoed', None):
                self.servoed = [False] * 6
            self._add_volume_servo(period)
        self._begin_shear(velocity, constant_volume)

    def volume_servo(self):
        """Constant-volume shear: give the side walls the speed that brings the cross-section to
        volume / height at the next update (kinematic, self-correcting)."""
        lo, hi = self._faces()
        span, h_next = self._next_height(hi[1] - lo[1])
        width = math.sqrt(self.volume_target / h_next * (hi[0] - lo[0]) / (hi[2] - lo[2]))
        depth = self.volume_target / h_next / width
        w = self.wall_ids
        for axis, ids, size in ((0, (w[0], w[1]), width), (2, (w[4], w[5]), depth)):
            v = 0.5 * (size - (hi[axis] - lo[axis])) / span
            for i, sign in zip(ids, (-1.0, 1.0)):
                vel = Vector3(0, 0, 0)
                vel[axis] = sign * v
                O.bodies[i].state.vel = vel

    def info(self):
        d = Cell.info(self)
        d.update(servoed=getattr(self, 'servoed', None), servo_gain=getattr(self, 'servo_gain', None))
        return d

    @classmethod
    def _unbuilt(cls, info):
        c = cls(label=info['label'], build=False, thickness=info['thickness'])
        c.wall_ids = list(info['wall_ids'])
        c.bottom_id, c.top_id = c.wall_ids[2], c.wall_ids[3]
        if info.get('servoed'):
            c.servoed, c.servo_gain = list(info['servoed']), info['servo_gain']
        return c

    @classmethod
    def for_specimen(cls, diameter, height, scale, material, kn, confining, rate, gain, period):
        # side^2 = the cylinder's cross-section, so that both hold the same specimen; YADE's controller caps its
        # walls' speed, not their strain rate, and has a gain and a period of its own (kn, gain, period: unused)
        c = cls(0.5 * diameter * math.sqrt(math.pi), height, scale=scale, material=material)
        return c, c.engines(confining, max_vel=rate * height * scale)

    def _faces(self):
        return faces(self.wall_ids)

    def bounds(self):
        return self._faces()

    def cross_section(self):
        lo, hi = self._faces()
        return (hi[0] - lo[0]) * (hi[2] - lo[2])

    def lateral_area(self):
        lo, hi = self._faces()
        return 2.0 * ((hi[0] - lo[0]) + (hi[2] - lo[2])) * (hi[1] - lo[1])

    def lateral_contact_force(self):
        w = self.wall_ids
        return (O.forces.f(w[1])[0] - O.forces.f(w[0])[0] + O.forces.f(w[5])[2]
                - O.forces.f(w[4])[2])

    def wall_stresses(self):
        s = Cell.wall_stresses(self)
        lo, hi = self._faces()
        d = hi - lo
        w = self.wall_ids
        extra = self.extra_lateral_force() / self.lateral_area()
        s['x'] = 0.5 * (O.forces.f(w[1])[0] - O.forces.f(w[0])[0]) / (d[1] * d[2]) + extra
        s['z'] = 0.5 * (O.forces.f(w[5])[2] - O.forces.f(w[4])[2]) / (d[0] * d[1]) + extra
        return s

    def wall_distance(self, points):
        lo, hi = self._faces()
        p = np.asarray(points)
        return np.minimum((p - lo).min(axis=1), (hi - p).min(axis=1))
