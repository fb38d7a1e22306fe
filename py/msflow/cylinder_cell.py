"""The cylindrical cell: a ring of plates between two platens, moved by a Python servo that counts the pore
fluid's spring (:mod:`msflow.wall_servo`).

Conventions: :mod:`msflow.cell`.
"""
import math

import numpy as np
from yade import O, Quaternion, Vector3, utils
from yade.wrapper import PyRunner

from . import wall_servo
from .cell import Cell, _face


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
        #: Whether the servo counts the walls' own fluid springs as the engine measures them within a step
        #: (msflow.wall_servo; the box's servo does by default). Off here until the cylinder's documents
        #: (doc/validation.md, made with the cell's spring M A^2 / V) are run again with it.
        self.measured_spring = False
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

    @classmethod
    def _unbuilt(cls, info):
        c = cls(n_sides=info['n_sides'], thickness=info['thickness'], label=info['label'], build=False,
                kn=info['kn'])
        c.plate_ids, c.bottom_id, c.top_id = info['plate_ids'], info['bottom_id'], info['top_id']
        c.wall_ids = list(info['wall_ids'])
        c.gain, c.max_rate, c.period = info['gain'], info['max_rate'], info['period']
        c.fluid_modulus = info.get('fluid_modulus') or None  # 0.0 was 'not set' before the engine was asked
        return c

    @classmethod
    def for_specimen(cls, diameter, height, scale, material, kn, confining, rate, gain, period):
        c = cls(diameter, height, scale=scale, material=material, kn=kn)
        return c, c.engines(confining, gain=gain, max_rate=rate, period=period)

    def engines(self, target, gain=1.0, max_rate=2.0, period=4):
        """Return the servo engine holding *target* [Pa] (add it before NewtonIntegrator)."""
        self.target, self.gain, self.max_rate, self.period = target, gain, max_rate, period
        return [PyRunner(command=self._command('servo'), iterPeriod=period, label=self.label)]

    def start_shear(self, velocity=0.01, constant_volume=False):
        """Move the top platen down at *velocity* [m/s] (the bottom one stops); the servo keeps
        the lateral stress or, with *constant_volume*, the cell's current volume (the dry
        emulation of an undrained test)."""
        self._begin_shear(velocity, constant_volume)
        self.volume_target = self.volume()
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
        groups, walls = [], []  # (error [Pa], area, contact stiffness, speed cap), and each group's wall ids
        if not self.constant_volume:
            area = self.lateral_area()
            groups.append((self.lateral_stress() - self.target, area, self._contact_stiffness(self.plate_ids),
                           self._cap(area, self.apothem())))
            walls.append(list(self.plate_ids))
        goal = getattr(self, 'axial_goal', None)
        platens = ((self.top_id, 1.0), (self.bottom_id, -1.0)) if goal is None else ((self.top_id, 1.0),)
        if not self.shearing:
            extra = self.extra_axial_force()
            target = self.target if goal is None else goal(O.time)
            for i, sign in platens:
                groups.append(((sign * O.forces.f(i)[1] + extra) / a - target, a, self._contact_stiffness([i]),
                               self._cap(a, 0.5 * h)))
                walls.append([i])
        v = []
        if groups:
            e, areas, k, caps = zip(*groups)
            shear = -self.shear_velocity * a * self.period * O.dt if self.shearing else 0.0  # the top platen's
            measured = getattr(self, 'measured_spring', False) and self.fluid_modulus is None
            spring = wall_servo.wallSpring(walls) if measured else None
            v = list(wall_servo.cappedSpeeds(e, areas, k, self._fluid_modulus(), self.volume(), self.period * O.dt,
                                             self.gain, caps, shear, spring))
        if not self.shearing:  # the platens first: a constant-volume ring follows the stress-controlled one
            for (i, sign), vt in zip(platens, v[len(v) - len(platens):]):
                O.bodies[i].state.vel = Vector3(0, sign * vt, 0)
        if self.constant_volume:
            # the apothem that gives volume_target at the next update, reached in one period
            span, h_next = self._next_height(h)
            goal = math.sqrt(self.volume_target / (h_next * self.n_sides * self.tan))
            lateral = (goal - self.apothem()) / span
        else:
            lateral = v[0]
        states, normals = self._states()
        for st, n in zip(states, normals):
            st.vel = n * lateral

