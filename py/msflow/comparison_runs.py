"""One measured run of ``scripts/compare_flowengine.py``, as the subprocess worker does it: a shear of a saved
specimen with one method (curves, cost, and whether it stayed stable), or the cost per ball-step of each method
on a box of N balls.  Each function returns a JSON-able dict; nothing here prints or plots.

Cost is the wall time spent inside ``O.run`` only (stress sampling between chunks is excluded), divided by the
DEM steps and the balls.
"""
import json
import math
import time

import numpy as np
from yade import O

from . import comparison_methods as cm
from . import specimen as specimen_mod
from . import stress

#: The speed [m/s] at which the top wall shears the specimen, and the benchmark boxes of :func:`scaling`.
SHEAR_VELOCITY = 0.01
#: A run is called diverged when a sample is non-finite, a ball moves faster than MAX_SPEED [m/s] (100 x the
#: walls' SHEAR_VELOCITY) or |u| or p' exceeds MAX_STRESS_FACTOR x the confining stress.
MAX_SPEED = 1.0
MAX_STRESS_FACTOR = 50.0
#: DEM steps each method of :func:`scaling` runs before its cost is measured.
SCALING_WARMUP = 200


def _max_ball_speed(ball_ids):
    return max(O.bodies[i].state.vel.norm() for i in ball_ids)


def _sample(method, fluid, cell, ball_ids):
    ea, ev = cell.strains()
    lw = stress.love_weber(cell.volume(), ball_ids)
    sa, sl = cell.axial_stress(), cell.lateral_stress()
    return {'axial_strain': ea, 'volumetric_strain': ev, 'u': cm.mean_pressure(method, fluid, cell),
            'p_eff': stress.mean_stress(lw), 'q': sa - sl, 'sigma_axial': sa, 'sigma_lateral': sl,
            'speed': _max_ball_speed(ball_ids), 'iter': O.iter}


def _wall_stiffness(cell, balls, method, multipliers):
    """What a side wall's controller faces (see :mod:`msflow.servo_check`): the summed normal stiffness of its
    loaded contacts [N/m] (the controller's own estimate, mean over the four side walls) and, for a closed cell of
    fluid modulus Ew, the fluid's spring on it when the four move together, Ew A (4 A) / V [N/m]."""
    from .fluid_stiffness import wallStiffness
    from .servo_check import contactStiffness
    side = [cell.wall_ids[k] for k in (0, 1, 4, 5)]
    lo, hi = cell.bounds()
    d = hi - lo
    area = d[0] * d[1]
    return {'contacts': float(np.mean([contactStiffness(w) for w in side])),
            'fluid': wallStiffness(_fluid_modulus(method, multipliers) or 0.0, area, 4 * area, cell.volume())}


def _fluid_modulus(method, multipliers):
    """Ew [Pa] of a fluid *method* (for FlowEngine the Ew its K_f = Ew n0 matches), None without a fluid."""
    if method['kind'] not in ('msflow', 'flowengine'):
        return None
    return method.get('fluidModulus', cm.EW_PAPER) * dict(multipliers or {}).get('modulus', 1.0)


def _settings(cell, ball_ids, method, multipliers, velocity, stress_factor):
    """How the shear was set up, read from its scene where the scene holds it: what the report says of the runs
    (the confining stress, friction and damping as the saved specimen has them, the fluid's modulus and
    permeability, the cell's size and the divergence detector's limits)."""
    from yade.wrapper import NewtonIntegrator
    lo, hi = cell.bounds()
    newton = [e for e in O.engines if isinstance(e, NewtonIntegrator)]
    side = [i for i in cell.wall_ids if i not in (cell.top_id, cell.bottom_id)]

    def mu(i):
        return math.tan(O.bodies[i].material.frictionAngle)
    fluid = method['kind'] in ('msflow', 'flowengine')
    return {'velocity': velocity, 'confining': cell.target, 'damping': newton[0].damping if newton else None,
            'friction': {'balls': mu(ball_ids[0]), 'platens': mu(cell.top_id), 'side walls': mu(side[0])},
            'fluid_modulus': _fluid_modulus(method, multipliers),
            'permeability': method.get('permeability', cm.K_PAPER) if fluid else None,
            'extent': float(max(hi - lo)), 'height': cell.height(),
            'divergence': {'max_speed': MAX_SPEED, 'stress_factor': stress_factor}}


def _diverged(row, confining, stress_factor=MAX_STRESS_FACTOR):
    vals = [row['u'], row['p_eff'], row['q'], row['speed']]
    if not all(math.isfinite(v) for v in vals):
        return 'non-finite sample'
    if row['speed'] > MAX_SPEED:
        return 'ball speed %.3g m/s > %g' % (row['speed'], MAX_SPEED)
    if stress_factor is None:
        return None
    lim = stress_factor * confining
    if abs(row['u']) > lim or abs(row['p_eff']) > lim:
        return '|u| or p\' above %g x confining' % stress_factor
    return None


def shear(specimen_path, method, strain, velocity=SHEAR_VELOCITY, points=50, dt_multiplier=1.0, multipliers=None,
          max_steps=None, stress_factor=MAX_STRESS_FACTOR, lateral_friction=None, jitter=0.0, jitter_seed=0):
    """Shear the specimen saved at *specimen_path* with *method* to axial *strain* (or *max_steps* DEM steps),
    sampling *points* times.  Returns status ('stable', 'diverged' or 'error'), the samples, and the cost.
    *stress_factor*: |u| or p' above this times the confining stress counts as divergence (None: only non-finite
    samples and fast balls do; a dilatant skeleton at constant volume legitimately reaches MPa).
    *lateral_friction*: friction of the side walls during shear (None: as prepared).
    *jitter* [m]: every ball is first moved by a random offset of at most this along each axis, drawn with
    *jitter_seed* (:func:`jitter_positions`): a replica of the same physics for an ensemble."""
    spec = specimen_mod.load(specimen_path)
    cell, balls = spec.cell, spec.ball_ids
    if lateral_friction is not None:
        specimen_mod.set_lateral_friction(cell, lateral_friction)
    if jitter:
        jitter_positions(balls, jitter, jitter_seed)
    O.dt *= dt_multiplier
    fluid = cm.attach(method, cell, balls, velocity, multipliers)
    stiff = _wall_stiffness(cell, balls, method, multipliers)
    steps = int(math.ceil(strain * cell.height() / (velocity * O.dt)))
    if max_steps:
        steps = min(steps, int(max_steps))
    chunk = max(1, steps // points)
    out = {'method': method, 'label': cm.label(method), 'balls': len(balls), 'dt': O.dt,
           'dt_multiplier': dt_multiplier, 'multipliers': dict(multipliers or {}), 'e0_cell': spec.e0_cell,
           'state': spec.state, 'porosity0': cm.porosity(cell, balls), 'status': 'stable', 'message': '',
           'rows': [], 'wall_stiffness': stiff, 'lateral_friction': lateral_friction,
           'settings': _settings(cell, balls, method, multipliers, velocity, stress_factor)}
    first = _sample(method, fluid, cell, balls)
    first['u'] = 0.0 if method['kind'] != 'cv' else first['u']  # excess pore pressure at shear start (FlowEngine: NaN until it ran)
    out['rows'].append(first)
    wall, done = 0.0, 0
    if fluid is not None and method['kind'] == 'msflow':
        fluid.resetTimers()
    try:
        while done < steps:
            n = min(chunk, steps - done)
            t0 = time.perf_counter()
            O.run(n, True)
            wall += time.perf_counter() - t0
            done += n
            row = _sample(method, fluid, cell, balls)
            out['rows'].append(row)
            why = _diverged(row, cell.target, stress_factor)
            if why:
                out.update(status='diverged', message='%s after %d steps' % (why, done))
                break
    except (FloatingPointError, RuntimeError, ValueError) as err:
        err = getattr(fluid, 'lastError', None) or err  # YADE reports a PyRunner's exception as 'PyRunner error.'
        out.update(status='error', message='%s: %s (after about %d steps)' % (type(err).__name__, err, done))
    out.update(steps=done, wall_s=wall, ns_per_ball_step=1e9 * wall / max(done, 1) / len(balls))
    lat = [abs(r['sigma_lateral'] / cell.target - 1.0) for r in out['rows'][1:] if math.isfinite(r['sigma_lateral'])]
    out['lateral_error'] = max(lat) if lat else math.nan  # how well the total lateral stress was held (cv: not held)
    if fluid is not None and method['kind'] == 'msflow':
        out.update(msflow_info(fluid))
    return out


def jitter_positions(ball_ids, amplitude, seed):
    """Move each ball by an offset drawn uniformly from [-amplitude, amplitude] [m] along each axis (numpy's
    default generator seeded with *seed*, so a replica is reproducible).  At 1e-9 m it changes a contact's force
    by about 1 % of the specimen's at 20 kPa (kn 1.6e7 N/m against overlaps of about 1e-7 m): no physics, but
    enough to start the shear's chaos on another trajectory."""
    rng = np.random.default_rng(seed)
    offsets = rng.uniform(-amplitude, amplitude, (len(ball_ids), 3))
    for i, d in zip(ball_ids, offsets):
        s = O.bodies[i].state
        s.pos = s.pos + type(s.pos)(*d)


def msflow_info(fluid):
    """What msflow's engine chose and where its time went."""
    from .drainage import pickMode
    info = {'chosen_mode': fluid.chosenMode, 'chosen_every': fluid.chosenEvery,
            'drainage_number': fluid.drainageNumber, 'timers': dict(fluid.timers()),
            'mean_members': _mean_members(fluid)}
    if fluid.mode == 'auto' and fluid.drainageNumber == fluid.drainageNumber:
        info['why'] = pickMode(fluid.drainageNumber, None, permeability=fluid.permeability,
                               drained=bool(fluid.drainedWalls), closed=True, lumpedBelow=fluid.lumpedBelow,
                               undrainedAbove=fluid.undrainedAbove)[1]
    return info


def _mean_members(fluid):
    """Balls per measurement sphere at the core's last update (None if the engine stopped before it had one)."""
    try:
        return fluid.diagnostics().get('meanMembers') or None
    except (FloatingPointError, RuntimeError, ValueError):
        return None


def scaling(n_balls, methods, steps, warmup=SCALING_WARMUP, consolidate_steps=10000, partial_path=None, seed=1,
            velocity=SHEAR_VELOCITY):
    """Cost per ball-step of each of *methods* on a dry box of *n_balls* (:mod:`msflow.benchmark_scene`: a relaxed
    random packing loaded by the walls for at most *consolidate_steps*, the same box on every machine) sheared
    at *velocity*, over *steps* DEM steps after *warmup*.  With *partial_path*, the results so far are written there
    after each method (a crash keeps the ones before).  YADE's per-engine timing is on for every method."""
    from .benchmark_scene import consolidatedBox, startShear
    from .scene_bodies import contactsPerBall
    t0 = time.perf_counter()
    triax, n = consolidatedBox(n_balls, seed=seed, maxSeconds=math.inf, maxSteps=consolidate_steps, start='relaxed')
    res = {'balls': n, 'consolidate_s': time.perf_counter() - t0, 'consolidate_steps': O.iter, 'steps': steps,
           'mean_stress': -triax.meanStress, 'contacts_per_ball': contactsPerBall(n), 'runs': [],
           'warmup': warmup, 'velocity': velocity, 'confining': -triax.goal1}
    O.saveTmp('msflow-comparison-scaling')
    for method in methods:
        O.loadTmp('msflow-comparison-scaling')
        triax = [e for e in O.engines if e.label == 'triax'][0]
        startShear(triax, velocity)
        O.run(1, True)
        vb = sum(4.0 / 3.0 * math.pi * b.shape.radius ** 3 for b in O.bodies if b.shape.__class__.__name__ == 'Sphere')
        n0 = 1.0 - vb / (triax.width * triax.height * triax.depth)
        res.setdefault('solid_fraction', 1.0 - n0)  # when the shear starts (the same for every method)
        fluid = None
        if method['kind'] != 'dry':
            # a cost measurement on a box consolidated for a bounded wall time: the servo check is off (its
            # wall contacts may be too few for it), and the report says so
            fluid = cm.attach_fluid(dict(method, servoLimit=0.0) if method['kind'] == 'msflow' else method,
                                    list(range(6)), 0.0, n0)
        O.timingEnabled = True
        O.run(warmup, True)
        for e in O.engines:
            e.execTime = 0
        before = None
        if fluid is not None and method['kind'] == 'msflow':
            fluid.resetTimers()
            before = fluid.diagnostics()
        t1 = time.perf_counter()
        O.run(steps, True)
        wall = time.perf_counter() - t1
        O.timingEnabled = False
        run = {'method': method, 'label': cm.label(method), 'wall_s': wall,
               'ns_per_ball_step': 1e9 * wall / steps / n,
               'engines_ns': {(e.label or type(e).__name__): int(e.execTime) for e in O.engines}}
        if before is not None:
            run.update(msflow_info(fluid))
            after = fluid.diagnostics()
            run['core_updates'], run['membership_rebuilds'], run['local_rebuilds'] = (
                after.get(k, 0) - before.get(k, 0) for k in ('updates', 'membershipRebuilds', 'membershipLocalRebuilds'))
        if fluid is not None and method['kind'] == 'flowengine':
            run['u'] = fluid.averagePressure()
        res['runs'].append(run)
        if partial_path:
            with open(partial_path, 'w') as f:
                json.dump(res, f)
    return res


def prepare(state, seed, path):
    """Prepare the paper's box specimen (*state* 'loose' or 'dense') and save it to *path*."""
    t0 = time.perf_counter()
    spec = specimen_mod.prepare('box', state, seed=seed)
    specimen_mod.save(spec, path)
    return {'state': state, 'seed': seed, 'path': path, 'n_balls': spec.n_balls, 'e0_cell': spec.e0_cell,
            'e0_inner': spec.e0_inner, 'converged': bool(spec.converged), 'prepare_s': time.perf_counter() - t0}
