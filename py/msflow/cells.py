"""Triaxial cells for msflow specimens: a box of six walls and a cylinder of plates.

Both cells are made of YADE bodies, so YADE's own contact law acts between the balls and the
cell, and both use the same conventions:

* the axial direction is *y* (axis 1), as in YADE's :yref:`TriaxialStressController`, and the
  cell's axis is the y axis (both platens move while consolidating, so the bottom face is not
  at y = 0 afterwards: use :meth:`Cell.bounds`);
* stresses are in Pa and **compression is positive**;
* a cell knows its current geometry (:meth:`Cell.height`, :meth:`Cell.volume`,
  :meth:`Cell.lateral_area`, :meth:`Cell.wall_distance`) and its wall stresses
  (:meth:`Cell.axial_stress`, :meth:`Cell.lateral_stress`);
* the lateral stress is *total normal force on the lateral wall / lateral area*, where the force
  is the contact force read from ``O.forces`` plus :meth:`Cell.extra_lateral_force`, a hook
  that returns 0 here and that a fluid engine overrides (or replaces) to add its pore force on
  the lateral wall; the servo of the cylinder then holds the *total* lateral stress.

:class:`BoxCell` is driven by YADE's :yref:`TriaxialStressController`; :class:`CylinderCell`
is a ring of thin boxes whose radius a Python servo (a :yref:`PyRunner`) adjusts.
"""
import math

import numpy as np
from yade import O, utils
from yade.wrapper import NewtonIntegrator, PyRunner, Sphere, TranslationEngine, TriaxialStressController
from yade import Quaternion, Vector3

from . import wall_servo

#: Cells alive in this process, by label, so that a PyRunner command string can reach them.
REGISTRY = {}


def _face(body_id, axis, sign):
    """Coordinate along *axis* of the face of box *body_id* whose outward normal is ``sign*axis``."""
    b = O.bodies[body_id]
    return b.state.pos[axis] + sign * b.shape.extents[axis]


class Cell(object):
    """Common interface of the triaxial cells (see the module docstring for conventions).

    Subclasses set :attr:`wall_ids`, :attr:`bottom_id`, :attr:`top_id` and implement the
    geometry and stress methods.  :attr:`target` is the confining stress [Pa] that the cell holds
    laterally (and axially until :meth:`start_shear`).
    """
    axis = 1
    kind = 'cell'

    def __init__(self, label):
        self.label = label
        self.wall_ids = []
        self.bottom_id = self.top_id = None
        self.target = 0.0
        self.shearing = False
        self.constant_volume = False
        self.shear_velocity = 0.0
        self.ref_height = self.ref_volume = None
        REGISTRY[label] = self

    # --- geometry -------------------------------------------------------------------------
    def height(self):
        """Distance between the inner faces of the platens [m]."""
        return _face(self.top_id, 1, -1) - _face(self.bottom_id, 1, +1)

    def cross_section(self):
        """Area of the horizontal cross-section [m^2]."""
        raise NotImplementedError

    def lateral_area(self):
        """Area of the lateral wall in contact with the specimen [m^2]."""
        raise NotImplementedError

    def volume(self):
        """Volume enclosed by the cell's inner faces [m^3]."""
        return self.cross_section() * self.height()

    def wall_distance(self, points):
        """Distance [m] from each of *points* (n x 3 array) to the nearest inner face; negative outside."""
        raise NotImplementedError

    def bounds(self):
        """Axis-aligned bounds (lo, hi) of the enclosed volume, as two numpy arrays."""
        raise NotImplementedError

    def porosity(self):
        """1 - ball volume / cell volume, floored at 0.01: every Sphere in the scene counts, summed again only when
        the body count changes (radii are taken as fixed)."""
        cached = getattr(self, '_balls', None)
        if cached is None or cached[0] != len(O.bodies):
            cached = self._balls = (len(O.bodies), sum(4.0 / 3.0 * math.pi * b.shape.radius ** 3 for b in O.bodies
                                                       if isinstance(b.shape, Sphere)))
        return max(1.0 - cached[1] / self.volume(), 0.01)

    def fluid_servo(self):
        """Let the cell's servo count the pore fluid's spring (:mod:`msflow.wall_servo`); the cylinder always does."""

    # --- stresses -------------------------------------------------------------------------
    def extra_lateral_force(self):
        """Extra normal force [N] on the whole lateral wall, outward positive, added to the force
        read from ``O.forces`` when the lateral stress is measured.  0 here.  ``O.forces`` already
        includes YADE permanent forces, which is how :class:`msflow.MeasurementSphereFlowEngine`
        puts its pore force on the walls, so that engine needs no hook; one that adds its wall
        forces otherwise overrides this (or assigns a callable to the instance attribute)."""
        return 0.0

    def lateral_contact_force(self):
        """Total outward normal force [N] on the lateral wall read from ``O.forces`` (contact forces and
        any permanent forces, such as a pore-fluid engine's)."""
        raise NotImplementedError

    def lateral_stress(self):
        """Total lateral stress [Pa]: (contact force + :meth:`extra_lateral_force`) / lateral area."""
        return (self.lateral_contact_force() + self.extra_lateral_force()) / self.lateral_area()

    def extra_axial_force(self):
        """Like :meth:`extra_lateral_force`, for each platen (force pushing it outward) [N]."""
        return 0.0

    def axial_stress(self):
        """Total axial stress [Pa]: mean of the forces pushing the two platens apart / cross-section."""
        f = 0.5 * (O.forces.f(self.top_id)[1] - O.forces.f(self.bottom_id)[1])
        return (f + self.extra_axial_force()) / self.cross_section()

    def wall_stresses(self):
        """Dict of wall stresses [Pa]: 'axial', 'lateral', 'top', 'bottom' (and per-wall ones in a box)."""
        a = self.cross_section()
        return {'axial': self.axial_stress(), 'lateral': self.lateral_stress(),
                'top': (O.forces.f(self.top_id)[1] + self.extra_axial_force()) / a,
                'bottom': (-O.forces.f(self.bottom_id)[1] + self.extra_axial_force()) / a}

    # --- control --------------------------------------------------------------------------
    def hold_axial_stress(self, goal):
        """Stress control of the top platen: from now on it moves so that the total stress on it follows
        ``goal(t)`` [Pa] (t: ``O.time``, a callable), the bottom platen stays still and the lateral stress is held
        at :attr:`target` as before (a cyclic or stress-controlled triaxial test; :mod:`msflow.cyclic`). The
        platen is one more wall of the cell's servo, solved with the others and the pore fluid's spring
        (:mod:`msflow.wall_servo`)."""
        if not callable(goal):
            raise TypeError('hold_axial_stress: goal must be a callable of the time, got %r' % (goal,))
        self.axial_goal, self.shearing = goal, False
        O.bodies[self.bottom_id].state.vel = Vector3(0, 0, 0)

    def set_reference(self):
        """Store the current height and volume as the zero of axial and volumetric strain."""
        self.ref_height, self.ref_volume = self.height(), self.volume()

    def strains(self):
        """(axial, volumetric) strain since :meth:`set_reference`, compression positive."""
        return (1.0 - self.height() / self.ref_height, 1.0 - self.volume() / self.ref_volume)

    def at_target(self, tol):
        """True if every controlled wall stress is within *tol* (relative) of :attr:`target`."""
        s = self.wall_stresses()
        keys = ['lateral'] if self.shearing else ['lateral', 'top', 'bottom']
        return all(abs(s[k] / self.target - 1.0) < tol for k in keys)

    def info(self):
        """Plain dict describing the cell, enough to rebuild this object after ``O.load``."""
        return {'kind': self.kind, 'label': self.label, 'wall_ids': list(self.wall_ids),
                'thickness': getattr(self, 'thickness', 0.0),
                'target': self.target, 'shearing': self.shearing,
                'constant_volume': self.constant_volume,
                'volume_target': getattr(self, 'volume_target', None),
                'shear_velocity': self.shear_velocity,
                'ref_height': self.ref_height, 'ref_volume': self.ref_volume}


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

    def fluid_servo(self, gain=1.0):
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
        whole of it, held the loose box's side walls within 1.3 % of 20 kPa through 10,000 steps of undrained
        shear at water's modulus and within 1.4 % at the paper's (0.25, the cylinder's gain 1 every 4 steps,
        trailed by 12 % and 6 %): the specimen behind the walls is softer than their contacts, so a whole
        correction still falls short and does not overshoot."""
        label = self.label + '_servo'
        if any(e.label == label for e in O.engines):
            return
        tsc = self.controller()
        self.servoed = [bool(getattr(tsc, f)) for f in self._FLAGS]
        for f in self._FLAGS:
            setattr(tsc, f, False)
        self.servo_gain = gain
        self._tsc, self._calls = tsc, 0  # (a scene loaded again gets fresh contact stiffnesses)
        engines = list(O.engines)
        k = [j for j, e in enumerate(engines) if e is tsc or e.label == self.label][0]
        cmd = 'import sys; sys.modules[%r].REGISTRY[%r].box_servo()' % (__name__, self.label)
        engines.insert(k + 1, PyRunner(command=cmd, iterPeriod=1, label=label))
        O.engines = engines

    def hold_axial_stress(self, goal):
        # The cylinder's servo reads axial_goal itself; the box's servo follows the controller's goal2, set from
        # it every step just before the servo.
        Cell.hold_axial_stress(self, goal)
        self.fluid_servo()
        tsc = self._controller()
        tsc.stressMask = 7
        self.servoed[2], self.servoed[3] = False, True  # bottom still, top stress-controlled
        label = self.label + '_axial'
        if not any(e.label == label for e in O.engines):
            engines = list(O.engines)
            k = [j for j, e in enumerate(engines) if e.label == self.label + '_servo'][0]
            cmd = 'import sys; sys.modules[%r].REGISTRY[%r].axial_goal_step()' % (__name__, self.label)
            engines.insert(k, PyRunner(command=cmd, iterPeriod=1, label=label))
            O.engines = engines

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
        cap = 3.0 * size / size.sum() * tsc.max_vel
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
            errors = [out * O.forces.f(self.wall_ids[k])[axis] / area[axis] + goals[axis] for k, axis, out in stressed]
            # what the other walls will do to the volume in this step: strain-controlled ones at their rate, the
            # sheared platen at the shear speed (the controller zeroes its velocity before the TranslationEngine)
            ids = [j for j, _, _ in stressed]
            others = sum(area[axis] * 0.5 * goals[axis] * size[axis] for k, axis, _ in walls if k not in ids) * O.dt
            if self.shearing:
                others -= area[1] * self.shear_velocity * O.dt
            d = wall_servo.displacements(errors, [area[axis] for _, axis, _ in stressed], [self._kc[k] for k, _, _ in stressed],
                                         wall_servo.fluidModulus(self.porosity()), float(np.prod(size)), others)
            v = wall_servo.speeds(d, O.dt, self.servo_gain, [cap[axis] for _, axis, _ in stressed])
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
        O.bodies[self.bottom_id].state.vel = Vector3(0, 0, 0)
        eng = list(O.engines)
        k = [j for j, e in enumerate(eng) if isinstance(e, NewtonIntegrator)][0]
        eng.insert(k, TranslationEngine(ids=[self.top_id], translationAxis=(0, -1, 0),
                                        velocity=velocity, label=self.label + '_shear'))
        if constant_volume:
            tsc.wall_left_activated = tsc.wall_right_activated = False
            tsc.wall_front_activated = tsc.wall_back_activated = False
            if getattr(self, 'servoed', None):
                self.servoed = [False] * 6
            self.volume_target, self.period = self.volume(), period
            cmd = 'import sys; sys.modules[%r].REGISTRY[%r].volume_servo()' % (__name__, self.label)
            eng.insert(k, PyRunner(command=cmd, iterPeriod=period, initRun=True,
                                   label=self.label + '_volume'))
        O.engines = eng
        self.shearing, self.shear_velocity = True, velocity
        self.constant_volume = constant_volume

    def volume_servo(self):
        """Constant-volume shear: give the side walls the speed that brings the cross-section to
        volume / height at the next update (kinematic, self-correcting)."""
        lo, hi = self._faces()
        span = self.period * O.dt
        h_next = (hi[1] - lo[1]) - self.shear_velocity * span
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

    def _faces(self):
        w = self.wall_ids
        return (np.array([_face(w[0], 0, +1), _face(w[2], 1, +1), _face(w[4], 2, +1)]),
                np.array([_face(w[1], 0, -1), _face(w[3], 1, -1), _face(w[5], 2, -1)]))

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

    def at_target(self, tol):
        s = self.wall_stresses()
        keys = ['x', 'z'] if self.shearing else ['x', 'z', 'top', 'bottom']
        return all(abs(s[k] / self.target - 1.0) < tol for k in keys)

    def wall_distance(self, points):
        lo, hi = self._faces()
        p = np.asarray(points)
        return np.minimum((p - lo).min(axis=1), (hi - p).min(axis=1))


class CylinderCell(Cell):
    """Cylindrical cell: a ring of *n_sides* thin :yref:`Box` plates (a regular prism) between two
    box platens.  A Python servo (a :yref:`PyRunner` labelled ``<label>``) moves the plates
    radially, all at one speed, to hold the total lateral stress at :attr:`target`, and moves the
    top platen to hold the axial stress (until :meth:`start_shear`, after which the top platen
    moves down at a constant speed while the lateral stress is still held).

    The prism's apothem *a* (axis to inner face of a plate) is chosen so that its cross-section
    ``n a^2 tan(pi/n)`` equals that of the circle of diameter *diameter*; all areas and volumes
    use the prism's exact geometry.

    Servo (run every *period* steps).  With *K* the summed normal stiffness of the contacts on
    the controlled wall and *dF* = (measured - target stress) x area, the wall is given the
    velocity ``v = gain * dF / (K * period * dt)`` (capped, see below), i.e. it moves in one
    servo period by *gain* times the displacement that would cancel the stress error if only the
    wall contacts deformed.  The specimen behind them is softer, so the true correction is
    smaller.  Measured (185 balls, period 10): gain 1 settles, gain 3 oscillates and gain 10
    diverges; the defaults, gain 1 every 4 steps, hold 20 kPa to <0.1 % at rest and to a few
    per cent during shear at 0.01 m/s.  Speeds are capped so that no strain rate exceeds
    *max_rate* [1/s]: *max_rate* x apothem for the plates and *max_rate* x height / 2 for each
    platen; a cloud with no contact is thus compressed at equal strain rates axially and
    laterally and keeps its shape.  Both platens move while consolidating (so that the specimen
    is squeezed, not pushed as a plug through the ring against the local damping); from
    :meth:`start_shear` on, the bottom platen is fixed.

    :param float diameter: equivalent diameter of the cross-section [m].
    :param float height: inner height [m].
    :param float scale: initial size / nominal size (>1 leaves room for a loose cloud).
    :param int n_sides: number of plates in the ring.
    :param int material: id of the wall material.
    :param float thickness: plate and platen thickness [m].
    """
    kind = 'cylinder'

    def __init__(self, diameter=0.05, height=0.1, scale=1.0, n_sides=24, material=-1,
                 thickness=0.002, label='cylcell', build=True, kn=None):
        Cell.__init__(self, label)
        self.n_sides, self.thickness = n_sides, thickness
        self.tan = math.tan(math.pi / n_sides)
        ang = 2.0 * math.pi * np.arange(n_sides) / n_sides
        self.normals = np.column_stack([np.cos(ang), np.zeros(n_sides), np.sin(ang)])
        self.kn = kn
        self.gain, self.max_rate, self.period = 1.0, 2.0, 4
        #: Stiffness M [Pa] of the pore fluid that the servo counts in the walls' stiffness; None: the fluid engine's
        #: in O.engines (msflow.wall_servo), 0: none.
        self.fluid_modulus = None
        if build:
            a0 = 0.5 * diameter * math.sqrt(math.pi / (n_sides * self.tan)) * scale
            h0 = height * scale
            t = thickness
            half_w = 1.02 * a0 * self.tan + t           # plate half-width: closes the ring at a <= a0
            plates = []
            for k in range(n_sides):
                n = Vector3(*self.normals[k])
                c = n * (a0 + 0.5 * t) + Vector3(0, 0.5 * h0, 0)
                plates.append(utils.box(c, (0.5 * t, 0.5 * h0 + 2 * t, half_w),
                                        orientation=Quaternion((0, 1, 0), -ang[k]), fixed=True,
                                        wire=True, color=(0.6, 0.6, 0.6), material=material))
            ext = (a0 + 2 * t, 0.5 * t, a0 + 2 * t)
            bottom = utils.box((0, -0.5 * t, 0), ext, fixed=True, wire=True, material=material)
            top = utils.box((0, h0 + 0.5 * t, 0), ext, fixed=True, wire=True, material=material)
            self.plate_ids = list(O.bodies.append(plates))
            self.bottom_id, self.top_id = O.bodies.append([bottom, top])
            self.wall_ids = self.plate_ids + [self.bottom_id, self.top_id]
        else:
            self.plate_ids = []

    def info(self):
        d = Cell.info(self)
        d.update(n_sides=self.n_sides, plate_ids=self.plate_ids,
                 bottom_id=self.bottom_id, top_id=self.top_id, kn=self.kn, gain=self.gain,
                 max_rate=self.max_rate, period=self.period, fluid_modulus=self.fluid_modulus)
        return d

    def engines(self, target, gain=1.0, max_rate=2.0, period=4):
        """Return the servo engine holding *target* [Pa] (add it before NewtonIntegrator)."""
        self.target, self.gain, self.max_rate, self.period = target, gain, max_rate, period
        cmd = 'import sys; sys.modules[%r].REGISTRY[%r].servo()' % (__name__, self.label)
        return [PyRunner(command=cmd, iterPeriod=period, label=self.label)]

    def start_shear(self, velocity=0.01, constant_volume=False):
        """Move the top platen down at *velocity* [m/s] (the bottom one stops); the servo keeps
        the lateral stress or, with *constant_volume*, the cell's current volume (the dry
        emulation of an undrained test)."""
        self.shearing, self.shear_velocity = True, velocity
        self.constant_volume, self.volume_target = constant_volume, self.volume()
        O.bodies[self.bottom_id].state.vel = Vector3(0, 0, 0)
        O.bodies[self.top_id].state.vel = Vector3(0, -velocity, 0)

    # --- geometry -------------------------------------------------------------------------
    def apothem(self):
        """Distance from the axis to the inner face of the plates [m]."""
        p = O.bodies[self.plate_ids[0]].state.pos
        return p[0] * self.normals[0, 0] + p[2] * self.normals[0, 2] - 0.5 * self.thickness

    def diameter(self):
        """Equivalent diameter (circle of the same cross-section) [m]."""
        return 2.0 * math.sqrt(self.cross_section() / math.pi)

    def cross_section(self):
        a = self.apothem()
        return self.n_sides * a * a * self.tan

    def lateral_area(self):
        return 2.0 * self.n_sides * self.apothem() * self.tan * self.height()

    def bounds(self):
        r = self.apothem() / math.cos(math.pi / self.n_sides)
        return (np.array([-r, _face(self.bottom_id, 1, +1), -r]),
                np.array([r, _face(self.top_id, 1, -1), r]))

    def wall_distance(self, points):
        p = np.asarray(points)
        lat = self.apothem() - (p @ self.normals.T).max(axis=1)
        return np.minimum(lat, np.minimum(p[:, 1] - _face(self.bottom_id, 1, +1),
                                          _face(self.top_id, 1, -1) - p[:, 1]))

    # --- stress and servo -----------------------------------------------------------------
    def lateral_contact_force(self):
        f = 0.0
        for k, i in enumerate(self.plate_ids):
            v = O.forces.f(i)
            f += v[0] * self.normals[k, 0] + v[2] * self.normals[k, 2]
        return f

    def _states(self):
        # Keyed on a plate's State too: after O.loadTmp or O.reload the count is the same but the States are new,
        # and velocities set on the old ones would leave the plates still (measured: the closed cylinder at
        # water's modulus, its lateral stress at 265 x the target after 10,000 steps).
        cache = getattr(self, '_cache', None)
        if cache is None or len(O.bodies) != cache[0] or not cache[1] or cache[1][0] != O.bodies[self.plate_ids[0]].state:
            self._cache = (len(O.bodies), [O.bodies[i].state for i in self.plate_ids],
                           [Vector3(*n) for n in self.normals])
        return self._cache[1], self._cache[2]

    def _contact_stiffness(self, ids):
        """kn per contact of the bodies *ids* [N/m]."""
        n = 0
        for i in ids:
            n += len(O.interactions.withBody(i))
        return n * self.kn

    def _fluid_modulus(self):
        if self.fluid_modulus is not None:
            return self.fluid_modulus
        return wall_servo.fluidModulus(self.porosity())

    def _cap(self, area, size):
        """Speed cap [m/s]: *max_rate* x *size*, and the speed that keeps one new contact from overshooting the
        target by more than half of it within one servo period."""
        return min(self.max_rate * size, 0.5 * self.target * area / (self.kn * self.period * O.dt))

    def servo(self):
        """One servo update (called by the PyRunner): set plate and platen velocities (:mod:`msflow.wall_servo`:
        the ring and the platens are solved together, with the pore fluid's spring between them)."""
        h, a = self.height(), self.cross_section()
        groups = []  # (error [Pa], area, contact stiffness, speed cap)
        if not self.constant_volume:
            area = self.lateral_area()
            groups.append((self.lateral_stress() - self.target, area, self._contact_stiffness(self.plate_ids),
                           self._cap(area, self.apothem())))
        goal = getattr(self, 'axial_goal', None)
        platens = ((self.top_id, 1.0), (self.bottom_id, -1.0)) if goal is None else ((self.top_id, 1.0),)
        if not self.shearing:
            extra = self.extra_axial_force()
            target = self.target if goal is None else goal(O.time)
            for i, sign in platens:
                groups.append(((sign * O.forces.f(i)[1] + extra) / a - target, a, self._contact_stiffness([i]),
                               self._cap(a, 0.5 * h)))
        v = []
        if groups:
            e, areas, k, caps = zip(*groups)
            shear = -self.shear_velocity * a * self.period * O.dt if self.shearing else 0.0  # the top platen's
            d = wall_servo.displacements(e, areas, k, self._fluid_modulus(), self.volume(), shear)
            v = list(wall_servo.speeds(d, self.period * O.dt, self.gain, caps))
        if self.constant_volume:
            # the apothem that gives volume_target at the next update, reached in one period
            span = self.period * O.dt
            h_next = h - self.shear_velocity * span
            goal = math.sqrt(self.volume_target / (h_next * self.n_sides * self.tan))
            lateral = (goal - self.apothem()) / span
        else:
            lateral = v.pop(0)
        states, normals = self._states()
        for st, n in zip(states, normals):
            st.vel = n * lateral
        if self.shearing:
            return
        for (i, sign), vt in zip(platens, v):
            O.bodies[i].state.vel = Vector3(0, sign * vt, 0)


def restore(info):
    """Rebuild the Python cell object described by *info* (from :meth:`Cell.info`) after ``O.load``."""
    kind = info['kind']
    if kind == 'box':
        c = BoxCell(label=info['label'], build=False, thickness=info['thickness'])
        c.wall_ids = list(info['wall_ids'])
        c.bottom_id, c.top_id = c.wall_ids[2], c.wall_ids[3]
        if info.get('servoed'):
            c.servoed, c.servo_gain = list(info['servoed']), info['servo_gain']
    else:
        c = CylinderCell(n_sides=info['n_sides'], thickness=info['thickness'], label=info['label'],
                         build=False, kn=info['kn'])
        c.plate_ids, c.bottom_id, c.top_id = info['plate_ids'], info['bottom_id'], info['top_id']
        c.wall_ids = list(info['wall_ids'])
        c.gain, c.max_rate, c.period = info['gain'], info['max_rate'], info['period']
        c.fluid_modulus = info.get('fluid_modulus') or None  # 0.0 was 'not set' before the engine was asked
    for k in ('target', 'shearing', 'shear_velocity', 'ref_height', 'ref_volume'):
        setattr(c, k, info[k])
    c.constant_volume = info.get('constant_volume', False)
    c.volume_target = info.get('volume_target')
    return c
