"""The pore-pressure methods compared by ``scripts/compare_flowengine.py``, each attached to a scene in one call.

A *method* is a dict ``{'kind': ..., **options}``:

* ``dry``: no fluid, the side walls hold the confining stress (drained test);
* ``cv``: no fluid, the side walls keep the cell's volume constant (the incompressible undrained limit);
  the equivalent pore pressure is then ``confining - sigma'_3``;
* ``msflow``: :class:`msflow.MeasurementSphereFlowEngine` with the given keyword arguments;
* ``flowengine``: YADE's :yref:`FlowEngine` (DEM-PFV), undrained: all six boundaries no-flux, a compressible
  fluid of bulk modulus ``fluidBulkModulus``, Darcy conductivity ``k / (rho_w g)`` given as a negative
  ``permeabilityFactor`` (YADE reads a negative value as k/mu directly).

Matched pressure laws.  msflow's 'paper' law is ``du = -Ew deps_v`` (cell volumetric strain); FlowEngine's is
``du = -(K_f / n) deps_v`` (its pore volume is ``n V``).  :func:`attach` gives FlowEngine ``K_f = Ew * n0``, with
``n0`` the porosity of the whole cell when shear starts, so that both follow ``u = -Ew eps_v`` for a closed cell
(n changes by less than 1 % of itself over the shear).
"""
import inspect
import math

from yade import O
from yade.wrapper import InteractionLoop, NewtonIntegrator, PyRunner

from . import engine_list, runners
from .paper import PAPER_FLUID_MODULUS, PAPER_PERMEABILITY


RHO_W, G = 1000.0, 9.81
EW_PAPER = PAPER_FLUID_MODULUS
K_PAPER = PAPER_PERMEABILITY

#: FlowEngine settings called 'default' (YADE's own defaults for the cost knobs) and 'finest'.
FLOWENGINE_PRESETS = {
    'default': dict(meshUpdateInterval=1000, defTolerance=0.0, useSolver=3),
    'finest': dict(meshUpdateInterval=50, defTolerance=0.0, useSolver=3),
    'coarse': dict(meshUpdateInterval=5000, defTolerance=0.0, useSolver=3),
}


def label(method):
    """A short human-readable name of *method* (its 'name' if it has one)."""
    if method.get('name'):
        return method['name']
    k = method['kind']
    if k in ('dry', 'cv'):
        return {'dry': 'dry drained', 'cv': 'constant volume'}[k]
    opts = {a: b for a, b in method.items() if a != 'kind'}
    if k == 'msflow':
        parts = [str(opts.pop('mode', 'auto'))]
        if 'every' in opts:
            e = opts.pop('every')
            parts.append('every %d' % e if e else 'every auto')
    else:
        parts = [str(opts.pop('preset', 'default'))]
    parts += ['%s=%s' % (a, b) for a, b in sorted(opts.items())]
    return ('msflow ' if k == 'msflow' else 'FlowEngine ') + ', '.join(parts)


def _insert_before_newton(engine):
    return engine_list.insert_before(engine, NewtonIntegrator)


def _insert_after_interactions(engine):
    """Insert *engine* right after the InteractionLoop, before the cell's controller: FlowEngine adds its fluid
    forces with ``addF`` (they vanish at the next ForceResetter), so the controller must run after it to see
    them and hold the *total* lateral stress (placed after the controller, FlowEngine leaves the controller
    holding the effective stress at the confining value: measured 16.2 kPa total for 20 kPa)."""
    return engine_list.insert_after(engine, InteractionLoop)


def porosity(cell, ball_ids):
    """Porosity of the whole cell: 1 - ball volume / cell volume."""
    vb = sum(4.0 / 3.0 * math.pi * O.bodies[i].shape.radius ** 3 for i in ball_ids)
    return 1.0 - vb / cell.volume()


def start_shear(cell, velocity, constant_volume=False):
    """Start the cell's shear at *velocity*; at constant volume, with the cell's own volume servo when it has one,
    else with :class:`_VolumeKeeper`."""
    if not constant_volume:
        cell.start_shear(velocity)
        return
    if 'constant_volume' in inspect.signature(cell.start_shear).parameters:
        cell.start_shear(velocity, constant_volume=True)
        return
    cell.start_shear(velocity)
    _VolumeKeeper(cell).install()


class _VolumeKeeper(object):
    """Side walls of a :class:`msflow.cells.BoxCell` moved so that the volume stays at its value at shear start."""

    def __init__(self, cell, period=4):
        self.cell, self.period, self.volume = cell, period, cell.volume()

    def install(self):
        tsc = self.cell.controller()
        tsc.wall_left_activated = tsc.wall_right_activated = False
        tsc.wall_front_activated = tsc.wall_back_activated = False
        cmd = runners.command(self, runners.new_key(self.cell.label + '_volume'), 'step')
        _insert_before_newton(PyRunner(command=cmd, iterPeriod=self.period, initRun=True, label='cv_servo'))

    def step(self):
        from yade import Vector3
        lo, hi = self.cell.bounds()
        span = self.period * O.dt
        h_next = (hi[1] - lo[1]) - self.cell.shear_velocity * span
        a_next = self.volume / h_next
        w = self.cell.wall_ids
        for axis, (i_lo, i_hi), other in ((0, (w[0], w[1]), 2), (2, (w[4], w[5]), 0)):
            size = math.sqrt(a_next * (hi[axis] - lo[axis]) / (hi[other] - lo[other]))
            v = 0.5 * (size - (hi[axis] - lo[axis])) / span
            vel = [0.0, 0.0, 0.0]
            vel[axis] = v
            O.bodies[i_hi].state.vel = Vector3(*vel)
            vel[axis] = -v
            O.bodies[i_lo].state.vel = Vector3(*vel)


def attach(method, cell, ball_ids, velocity, multipliers=None):
    """Start the shear of *cell* at *velocity* with *method*; return the fluid engine (None for dry and cv).

    *multipliers*: ``{'modulus': m}`` multiplies the fluid modulus (msflow's Ew, FlowEngine's K_f)."""
    n0 = porosity(cell, ball_ids)
    start_shear(cell, velocity, constant_volume=(method['kind'] == 'cv'))
    if method['kind'] in ('dry', 'cv'):
        return None
    return attach_fluid(method, cell.wall_ids, getattr(cell, 'thickness', 0.0), n0, multipliers)


def attach_fluid(method, wall_ids, wall_thickness, n0, multipliers=None):
    """Insert the fluid engine of *method* ('msflow' or 'flowengine') into ``O.engines`` and return it.

    *wall_ids*: the six box walls in ``aabbWalls`` order (x-, x+, y-, y+, z-, z+), which is also the order of
    FlowEngine's ``wallIds``; *wall_thickness*: their thickness [m]; *n0*: porosity of the cell, which sets
    FlowEngine's ``K_f = Ew n0`` (see the module docstring)."""
    m = dict(multipliers or {})
    kind = method['kind']
    opts = {a: b for a, b in method.items() if a not in ('kind', 'name')}
    if kind == 'msflow':
        from .engine import MeasurementSphereFlowEngine
        opts.setdefault('fluidModulus', EW_PAPER)
        opts['fluidModulus'] *= m.get('modulus', 1.0)
        opts.setdefault('permeability', K_PAPER)
        opts.setdefault('verbose', False)
        return _insert_before_newton(MeasurementSphereFlowEngine(label='fluid', **opts))
    if kind == 'flowengine':
        from yade.wrapper import FlowEngine
        preset = dict(FLOWENGINE_PRESETS[opts.pop('preset', 'default')])
        preset.update(opts)
        ew = preset.pop('fluidModulus', EW_PAPER) * m.get('modulus', 1.0)
        k = preset.pop('permeability', K_PAPER)
        fe = FlowEngine(dead=0, bndCondIsPressure=[0] * 6, boundaryUseMaxMin=[0] * 6,
                        fluidBulkModulus=ew * n0, permeabilityFactor=-k / (RHO_W * G),
                        wallIds=list(wall_ids), wallThickness=wall_thickness, label='flow', **preset)
        return _insert_after_interactions(fe)
    raise ValueError('unknown method kind %r' % kind)


def mean_pressure(method, fluid, cell):
    """Mean pore pressure [Pa] of the running *method* (cv: the equivalent ``confining - sigma'_3``)."""
    kind = method['kind']
    if kind == 'dry':
        return 0.0
    if kind == 'cv':
        return cell.target - cell.lateral_stress()
    if kind == 'msflow':
        return fluid.meanPressure()
    return fluid.averagePressure()
