"""How the runs were made, as the report states it: each fact read from the results (a shear run's ``settings``,
every worker's ``process``, the driver's ``machine``, a scaling box's own keys) or from the library constant that
sets it.  Results written before a fact was recorded fall back to the constant those runs used, or to None, and
the report then leaves the clause out."""
import inspect

from msflow import comparison_runs, specimen
from msflow.benchmark_scene import startShear
from msflow.comparison_methods import EW_PAPER, K_PAPER
from msflow.engine_attributes import ATTRIBUTES
from msflow.fluid_stiffness import stableEvery

from .lookup import AUTO, find, is_noise


def shear_runs(data):
    """Every shear run, of every scene."""
    return [r for runs in data['shear'].values() for r in runs]


def _default(function, name):
    """The default of *function*'s parameter *name*: what a run that did not pass it used."""
    return inspect.signature(function).parameters[name].default


def setting(runs, key, default=None):
    """The first recorded ``settings[key]`` among *runs*, else *default*."""
    for r in runs:
        value = (r.get('settings') or {}).get(key)
        if value is not None:
            return value
    return default


def confining(data):
    """The confining stress [Pa] of the cells (the side walls' target)."""
    return setting(shear_runs(data), 'confining', specimen.CONFINING)


def kpa(pa):
    """A stress in kPa, as the prose writes it."""
    return '%.3g kPa' % (pa / 1e3)


def velocity(data):
    """The speed [m/s] of the top wall in the shear runs."""
    return setting(shear_runs(data), 'velocity', comparison_runs.SHEAR_VELOCITY)


def friction(data):
    """The friction coefficients of the balls, the platens and the side walls in the shear runs."""
    rec = setting(shear_runs(data), 'friction', {})
    return {k: rec.get(k, specimen.FRICTION) for k in ('balls', 'platens')}


def damping(data):
    """NewtonIntegrator's damping in the shear runs, None if not recorded."""
    return setting(shear_runs(data), 'damping')


def fluid(runs, key):
    """The fluid modulus (*key* 'fluid_modulus') or permeability ('permeability') of msflow's auto run among
    *runs*, else of its first msflow run but the noise floor, else the engine's default."""
    fallback = {'fluid_modulus': EW_PAPER, 'permeability': K_PAPER}[key]
    auto = find(runs, AUTO)
    msflow = [r for r in runs if r['method'].get('kind') == 'msflow' and not is_noise(r)]
    if not auto and not msflow:
        return fallback
    r = auto or msflow[0]
    option = r['method'].get({'fluid_modulus': 'fluidModulus', 'permeability': 'permeability'}[key])
    return setting([r], key, fallback if option is None else option)


def noise_factor(runs):
    """The noise floor's fluid modulus over auto's, or None if there is no noise run."""
    nz = next((r for r in runs if is_noise(r)), None)
    if nz is None:
        return None
    ew = setting([nz], 'fluid_modulus', nz['method'].get('fluidModulus', EW_PAPER))
    return ew / fluid(runs, 'fluid_modulus')


def _processes(data):
    cells = data['map_msflow'] + data['map_flowengine']
    return [x.get('process') for x in list(data['specimens'].values()) + shear_runs(data) + cells + data['scaling']
            if x and x.get('process')]


def yade_version(data):
    """The version of YADE the workers ran, None if not recorded."""
    return next((p['yade_version'] for p in _processes(data) if p.get('yade_version')), None)


def threads(items):
    """The distinct thread counts recorded by the workers of *items* (dicts with a 'process'), sorted."""
    return sorted(set(x['process']['threads'] for x in items if x and (x.get('process') or {}).get('threads')))


def all_threads(data):
    """The distinct thread counts of every worker of the run."""
    return sorted(set(p['threads'] for p in _processes(data) if p.get('threads')))


def cpu_count(data):
    """The machine's cores as the driver saw them, None if not recorded."""
    return (data.get('machine') or {}).get('cpu_count')


def divergence(cells):
    """The divergence detector's limits (ball speed [m/s], stress over the confining stress) of the map *cells*."""
    return setting(cells, 'divergence', {'max_speed': comparison_runs.MAX_SPEED,
                                         'stress_factor': comparison_runs.MAX_STRESS_FACTOR})


def moduli(data):
    """The fluid-modulus multipliers of the stability maps, in increasing order."""
    cells = data['map_msflow'] + data['map_flowengine']
    return sorted(set(c['modulus'] for c in cells)) or list(data['config'].get('map_moduli', []))


def engine_default(name):
    """The default of the msflow engine's attribute *name*."""
    return ATTRIBUTES[name][0]


def interval_rule():
    """(safety, cap) of the automatic update interval (:func:`msflow.fluid_stiffness.stableEvery`)."""
    return _default(stableEvery, 'safety'), _default(stableEvery, 'cap')


def scaling_box(s, key):
    """A scaling box's recorded *key* ('warmup', 'velocity', 'confining'), else what the older runs used."""
    if s.get(key) is not None:
        return s[key]
    return {'warmup': comparison_runs.SCALING_WARMUP, 'velocity': _default(startShear, 'velocity'),
            'confining': specimen.CONFINING}.get(key)


def mean_members(runs):
    """Balls per measurement sphere at the last update of the first msflow run that recorded it, or None."""
    return next((r["mean_members"] for r in runs if r and r.get("mean_members")), None)
