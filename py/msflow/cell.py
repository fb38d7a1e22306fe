"""What msflow's triaxial cells share: their interface (:class:`Cell`), the strains, the target test, the
constant-volume shear's kinematics and the way their servos are reached and rebuilt.

Conventions of every cell:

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

The kinds are :class:`msflow.box_cell.BoxCell` and :class:`msflow.cylinder_cell.CylinderCell`, listed by
name in :data:`msflow.cells.KINDS`.
"""
import math

from yade import O, Vector3
from yade.wrapper import Sphere

from . import fluid_stiffness
from . import runners


def _face(body_id, axis, sign):
    """Coordinate along *axis* of the face of box *body_id* whose outward normal is ``sign*axis``."""
    b = O.bodies[body_id]
    return b.state.pos[axis] + sign * b.shape.extents[axis]


class Cell(object):
    """Common interface of the triaxial cells (see the module docstring for conventions).

    Subclasses set :attr:`wall_ids`, :attr:`bottom_id`, :attr:`top_id` and implement the
    geometry and stress methods.  :attr:`target` is the confining stress [Pa] that the cell holds
    laterally (and axially until :meth:`start_shear`).  :attr:`key` is the cell's key in
    :mod:`msflow.runners`, which its PyRunners' commands name.
    """
    axis = 1
    kind = 'cell'
    #: The keys of :meth:`wall_stresses` that hold :attr:`target` laterally (:meth:`at_target`).
    lateral_keys = ('lateral',)

    def __init__(self, label):
        self.label = label
        self.key = runners.new_key(label)
        self.wall_ids = []
        self.bottom_id = self.top_id = None
        self.target = 0.0
        self.shearing = False
        self.constant_volume = False
        self.shear_velocity = 0.0
        self.ref_height = self.ref_volume = None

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
        return fluid_stiffness.cellPorosity(cached[1], self.volume())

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
    def hold_axial_stress(self, goal, constant_volume=False):
        """Stress control of the top platen: from now on it moves so that the total stress on it follows
        ``goal(t)`` [Pa] (t: ``O.time``, a callable), the bottom platen stays still and the lateral stress is held
        at :attr:`target` as before (a cyclic or stress-controlled triaxial test; :mod:`msflow.cyclic`). The
        platen is one more wall of the cell's servo, solved with the others and the pore fluid's spring
        (:mod:`msflow.wall_servo`). With *constant_volume* the lateral walls keep the cell's current volume
        instead, following the platen (the dry emulation of an undrained test)."""
        if not callable(goal):
            raise TypeError('hold_axial_stress: goal must be a callable of the time, got %r' % (goal,))
        self.axial_goal, self.shearing = goal, False
        self.constant_volume, self.volume_target = constant_volume, self.volume()
        O.bodies[self.bottom_id].state.vel = Vector3(0, 0, 0)

    def set_reference(self):
        """Store the current height and volume as the zero of axial and volumetric strain."""
        self.ref_height, self.ref_volume = self.height(), self.volume()

    def strains(self):
        """(axial, volumetric) strain since :meth:`set_reference`, compression positive."""
        return (1.0 - self.height() / self.ref_height, 1.0 - self.volume() / self.ref_volume)

    def at_target(self, tol):
        """True if every controlled wall stress (:attr:`lateral_keys`, and the platens' until the shear) is
        within *tol* (relative) of :attr:`target`."""
        s = self.wall_stresses()
        keys = list(self.lateral_keys) if self.shearing else list(self.lateral_keys) + ['top', 'bottom']
        return all(abs(s[k] / self.target - 1.0) < tol for k in keys)

    def _begin_shear(self, velocity, constant_volume):
        """The state of a shear at *velocity* [m/s] (the top platen's speed, down), at constant volume or at
        constant lateral stress; the bottom platen stops."""
        self.shearing, self.shear_velocity = True, velocity
        self.constant_volume = constant_volume
        O.bodies[self.bottom_id].state.vel = Vector3(0, 0, 0)

    def _next_height(self, height):
        """(period [s], height [m] at the servo's next update) from the current *height*: the top platen moves
        down at :attr:`shear_velocity` for one servo period, or, under :meth:`hold_axial_stress`, at the speed
        its servo gave it (set before this is asked).  A constant-volume servo gives the lateral walls the
        speed that brings the cross-section to :attr:`volume_target` / that height within the period
        (kinematic, so it corrects itself at every update)."""
        span = self.period * O.dt
        if not self.shearing and getattr(self, 'axial_goal', None) is not None:
            return span, height + O.bodies[self.top_id].state.vel[1] * span
        return span, height - self.shear_velocity * span

    # --- PyRunners and persistence --------------------------------------------------------
    def _command(self, method):
        """The PyRunner command calling this cell's *method* (:mod:`msflow.runners`, by :attr:`key`)."""
        return runners.command(self, self.key, method)

    def info(self):
        """Plain dict describing the cell, enough to rebuild this object after ``O.load``."""
        return {'kind': self.kind, 'label': self.label, 'key': self.key, 'wall_ids': list(self.wall_ids),
                'thickness': getattr(self, 'thickness', 0.0),
                'target': self.target, 'shearing': self.shearing,
                'constant_volume': self.constant_volume,
                'volume_target': getattr(self, 'volume_target', None),
                'shear_velocity': self.shear_velocity,
                'ref_height': self.ref_height, 'ref_volume': self.ref_volume}

    @classmethod
    def from_info(cls, info):
        """The cell described by *info* (from :meth:`info`), over its bodies already in the scene (after
        ``O.load`` or ``O.loadTmp``), registered again under its key so that the scene's PyRunners reach it."""
        c = cls._unbuilt(info)
        for k in ('target', 'shearing', 'shear_velocity', 'ref_height', 'ref_volume'):
            setattr(c, k, info[k])
        c.constant_volume = info.get('constant_volume', False)
        c.volume_target = info.get('volume_target')
        # scenes saved before msflow.runners name their cells by label (msflow.cells.REGISTRY)
        c.key = info.get('key') or info['label']
        runners.register(c, c.key)
        return c

    @classmethod
    def _unbuilt(cls, info):
        """The object of the kind's own part of *info*, its bodies not built."""
        raise NotImplementedError

    @classmethod
    def for_specimen(cls, diameter, height, scale, material, kn, confining, rate, gain, period):
        """A cell of nominal *diameter* and *height* [m] built *scale* times larger with walls of material
        *material* (contact stiffness *kn* [N/m]), and its engines holding *confining* [Pa], with walls no faster
        than strain rate *rate* [1/s] and a servo of *gain* every *period* steps, in the kind's own terms
        (stage 1 of :func:`msflow.specimen.prepare`).  Returns (cell, engines)."""
        raise NotImplementedError
