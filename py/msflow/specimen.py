"""Reproducible dry specimens of the reference paper's triaxial test (its Table 1), in YADE.

A specimen is made in four stages, all with YADE's own :yref:`FrictMat`,
:yref:`Law2_ScGeom_FrictPhys_CundallStrack` and :yref:`NewtonIntegrator` (damping 0.7):

1. a cell (:mod:`msflow.cells`) is built *scale* times larger than its final size;
2. *n* balls are placed in it at random, without overlap (random sequential addition with a
   ``numpy.random.default_rng(seed)`` generator: same seed, same specimen);
3. the walls compress the cloud isotropically to the confining stress with the contact friction
   set to *compaction_friction* (the knob that sets the void ratio: less friction, denser);
4. the friction of balls and walls is set to the paper's 0.6 and the specimen is brought to rest
   at the confining stress (all wall stresses within *tol_stress*, unbalanced force below
   *tol_unbalanced*).

The contact law's materials and their stiffness: :mod:`msflow.materials`; the search for the
compaction friction that gives the target void ratio: :mod:`msflow.specimen_targeting`.

Void ratio is reported two ways: over the whole cell (ball volume / cell volume), the definition
of a laboratory specimen and the one the targets refer to, and over an inner region more than
one ball diameter away from every wall (sampled on a grid), which is free of the wall effect of a
cell only five balls wide.
"""
import json
import math
import time

import numpy as np
from yade import O, utils
from yade.wrapper import (ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb, Bo1_Box_Aabb,
                          InteractionLoop, Ig2_Sphere_Sphere_ScGeom, Ig2_Box_Sphere_ScGeom,
                          Ip2_FrictMat_FrictMat_FrictPhys, Law2_ScGeom_FrictPhys_CundallStrack,
                          NewtonIntegrator)

from . import cells, grading
from . import specimen_targeting as targeting
from .materials import (BALL_DENSITY, FRICTION, KN, KS_OVER_KN, ball_material, contact_stiffness_check,  # noqa: F401
                        set_friction, set_lateral_friction, wall_material)

#: Ball diameter [m] and confinement [Pa] of the paper's Table 1 and triaxial section (its density,
#: stiffnesses and friction: :mod:`msflow.materials`).
BALL_DIAMETER = 0.01
CONFINING = 20e3
#: Nominal cell size [m]: cylinder diameter 0.05 and height 0.1; the box has the same volume.
CELL_DIAMETER = 0.05
CELL_HEIGHT = 0.1

#: Preparation protocols: target void ratio (sets the ball count from the nominal cell volume)
#: and the knobs of stages 2-3, with the starting value of the targeted knob and its range.
#: Values measured with scripts/make_specimens.py.
PROTOCOLS = {
    'loose': dict(e_target=1.03, compaction_friction=0.6, compaction_damping=0.7, size_spread=0.0,
                  knob_range=(0.0, 1.0), fallback_rate_factor=3.0),
    'dense': dict(e_target=0.80, compaction_friction=0.02, compaction_damping=0.3, size_spread=0.0,
                  knob_range=(0.0, 0.6), fallback_rate_factor=1.0 / 3.0),
    # between the paper's two, for the cyclic tests (msflow.cyclic): the loose protocol aimed lower
    'medium': dict(e_target=0.92, compaction_friction=0.3, compaction_damping=0.7, size_spread=0.0,
                   knob_range=(0.0, 1.0), fallback_rate_factor=3.0),
}
#: Tolerance on e0_cell of the issue (+-0.02) and the default of *e_tolerance*.
E_TOLERANCE = 0.02
#: Parameters common to all protocols (see :func:`prepare`).  Targeting (see :func:`prepare`):
#: *e_tolerance*, *max_attempts*, *target_knob* (the parameter varied), *knob_range* (its
#: bounds), *knob_slope* (mean d e0_cell / d sqrt(knob), the first step's slope).
DEFAULTS = dict(compaction_wall_friction=0.0, psd=None, scale=None, initial_fraction=0.2, compaction_rate=2.0, tol_stress=0.01,
                tol_unbalanced=0.01, max_steps=400000, dt_factor=0.5, gravity=0.0,
                compaction_damping=0.3, servo_gain=1.0, servo_period=4,
                e_tolerance=E_TOLERANCE, max_attempts=4, target_knob='compaction_friction',
                knob_range=(0.0, 1.0), knob_slope=0.25, fallback_rate_factor=None, e_measure='cell')


class Specimen(object):
    """A prepared specimen: what :func:`prepare` returns and :func:`load` restores.

    :ivar cell: the :class:`msflow.cells.Cell` holding it.
    :ivar list ball_ids: ids of the balls.  :ivar list wall_ids: ids of the cell's bodies.
    :ivar float e0_cell: void ratio over the whole cell.
    :ivar float e0_inner: void ratio more than *inner_margin* from every wall.
    :ivar int n_balls: number of balls.  :ivar int seed: seed of the random placement.
    :ivar str state: protocol name.  :ivar dict params: all preparation parameters.
    :ivar dict timings: wall-clock seconds and steps per stage.
    """

    def __init__(self, cell, ball_ids, seed, state, params):
        self.cell, self.ball_ids, self.seed, self.state = cell, list(ball_ids), seed, state
        self.wall_ids = list(cell.wall_ids)
        self.n_balls = len(self.ball_ids)
        self.params = dict(params)
        self.e0_cell = self.e0_inner = None
        self.inner_margin = BALL_DIAMETER
        self.timings = {}

    def measure(self):
        """Recompute :attr:`e0_cell` and :attr:`e0_inner` from the current scene."""
        self.e0_cell = void_ratio_cell(self.cell, self.ball_ids)
        self.e0_inner = void_ratio_inner(self.cell, self.ball_ids, self.inner_margin)
        return self

    def as_dict(self):
        """Plain dict (JSON-able) of everything but the scene."""
        return {'cell': self.cell.info(), 'ball_ids': self.ball_ids, 'wall_ids': self.wall_ids,
                'seed': self.seed, 'state': self.state, 'n_balls': self.n_balls,
                'e0_cell': self.e0_cell, 'e0_inner': self.e0_inner,
                'inner_margin': self.inner_margin, 'params': self.params,
                'timings': self.timings}

    def __repr__(self):
        return ('Specimen(%s %s, seed=%d, n=%d, e0_cell=%.3f, e0_inner=%.3f)'
                % (self.state, self.cell.kind, self.seed, self.n_balls, self.e0_cell,
                   self.e0_inner))


# --- scene pieces -------------------------------------------------------------------------------
def engines(cell_engines, gravity=0.0, damping=0.7):
    """The engine list: YADE's linear spring-slider law, the cell's engines, then Newton."""
    return [ForceResetter(),
            InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
            InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
                            [Ip2_FrictMat_FrictMat_FrictPhys()],
                            [Law2_ScGeom_FrictPhys_CundallStrack()])] + list(cell_engines) + [
            NewtonIntegrator(damping=damping, gravity=(0, -gravity, 0), label='newton')]


def random_cloud(cell, radii, rng, gap=1e-4, batch=2000, max_tries=2000):
    """Centres (n x 3 array) for balls of *radii* placed at random, without overlap, inside *cell*.

    Random sequential addition: candidates uniform in the cell's bounds, accepted if clear of the
    walls and of the balls already placed by *gap* [m].  Larger balls are placed first."""
    lo, hi = cell.bounds()
    order = np.argsort(-radii, kind='stable')
    pos = np.zeros((len(radii), 3))
    placed = 0
    for _ in range(max_tries):
        cand = lo + (hi - lo) * rng.random((batch, 3))
        for c in cand:
            r = radii[order[placed]]
            if cell.wall_distance(c[None, :])[0] < r + gap:
                continue
            if placed:
                d = np.linalg.norm(pos[order[:placed]] - c, axis=1)
                if np.any(d < radii[order[:placed]] + r + gap):
                    continue
            pos[order[placed]] = c
            placed += 1
            if placed == len(radii):
                return pos
    raise RuntimeError('random_cloud: could not place %d balls; increase the cell scale'
                       % len(radii))


def run_until(cell, tol_stress, tol_unbalanced, max_steps, chunk=500):
    """Run in chunks of *chunk* steps until the cell is at its target stress and the unbalanced
    force is small; return (steps run, converged)."""
    start = O.iter
    while O.iter - start < max_steps:
        O.run(chunk, True)
        if cell.at_target(tol_stress) and utils.unbalancedForce() < tol_unbalanced:
            return O.iter - start, True
    return O.iter - start, False


# --- void ratio ---------------------------------------------------------------------------------
def ball_volume(ball_ids):
    """Total volume of the balls [m^3] (overlaps, ~1e-5 of a diameter, are neglected)."""
    return sum(4.0 / 3.0 * math.pi * O.bodies[i].shape.radius ** 3 for i in ball_ids)


def void_ratio_cell(cell, ball_ids):
    """Void ratio over the whole cell: cell volume / ball volume - 1."""
    return cell.volume() / ball_volume(ball_ids) - 1.0


def void_ratio_inner(cell, ball_ids, margin=BALL_DIAMETER, spacing=5e-4):
    """Void ratio of the region more than *margin* [m] from every wall, sampled on a grid of
    points *spacing* [m] apart (porosity = fraction of points in no ball)."""
    lo, hi = cell.bounds()
    lo, hi = lo + margin, hi - margin
    n = np.maximum(((hi - lo) / spacing).astype(int), 1)
    axes = [lo[k] + spacing * (np.arange(n[k]) + 0.5) for k in range(3)]
    solid = np.zeros(n, dtype=bool)
    for i in ball_ids:
        b = O.bodies[i]
        c, r = np.array(b.state.pos), b.shape.radius
        sl, ax = [], []
        for k in range(3):
            i0, i1 = np.searchsorted(axes[k], [c[k] - r, c[k] + r])
            sl.append(slice(i0, i1))
            ax.append(axes[k][i0:i1] - c[k])
        if min(len(a) for a in ax) == 0:
            continue
        d2 = ax[0][:, None, None] ** 2 + ax[1][None, :, None] ** 2 + ax[2][None, None, :] ** 2
        solid[tuple(sl)] |= d2 < r * r
    x, y, z = np.meshgrid(*axes, indexing='ij')
    pts = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    inside = np.concatenate([cell.wall_distance(pts[k:k + 100000]) > margin
                             for k in range(0, len(pts), 100000)])
    s = solid.ravel()[inside]
    porosity = 1.0 - s.mean()
    return porosity / (1.0 - porosity)


# --- preparation --------------------------------------------------------------------------------
def _n_balls(e_target, mean_ball_volume):
    v = math.pi * 0.25 * CELL_DIAMETER ** 2 * CELL_HEIGHT
    return int(round(v / ((1.0 + e_target) * mean_ball_volume)))


def prepare(cell='cylinder', state='loose', seed=1, n_balls=None, verbose=False, **overrides):
    """Build a consolidated dry specimen in a fresh scene and return a :class:`Specimen`.

    :param str cell: 'cylinder' (:class:`msflow.cells.CylinderCell`) or 'box'
        (:class:`msflow.cells.BoxCell`).
    :param str state: a key of :data:`PROTOCOLS` ('loose', 'medium' or 'dense').
    :param int seed: seed of the random placement (and of the size spread).
    :param int n_balls: number of balls; default: the count that fills the nominal cell at
        *e_target*.
    :param overrides: any key of the protocol or of :data:`DEFAULTS`:
        *e_target*, *compaction_friction*, *compaction_wall_friction* (default 0: frictionless
        walls while compacting, so that the platens see the same stress; with friction the ring
        carries part of the axial load, as in a silo), *size_spread* (relative half-width of a uniform radius
        distribution, as makeCloud's rRelFuzz), *psd* (a grading curve instead: (sieve diameters [m],
        passing mass fractions), as makeCloud's psdSizes and psdCumm; :mod:`msflow.grading`), *scale* (initial cell size / nominal; default from *initial_fraction*, the
        solid fraction of the initial cloud), *compaction_rate* [1/s] (strain-rate limit of the walls while
        compacting), *tol_stress*, *tol_unbalanced*, *max_steps* (per stage), *dt_factor*
        (``O.dt = dt_factor * PWaveTimeStep()``), *gravity* [m/s^2] along -y (0: the specimen is
        weightless, so the 20 kPa is uniform; the paper's self-weight would add ~1.5 kPa over the
        height).

    Targeting the void ratio (:mod:`msflow.specimen_targeting`): with *e_tolerance* (default
    :data:`E_TOLERANCE`; ``None`` disables targeting, and it is disabled by default when
    *n_balls* is given, since the ball count then does not follow *e_target*) the specimen is
    prepared up to *max_attempts* times from the *same* random cloud (same seed), only the
    compaction friction changing, until ``|e0_cell - e_target| <= e_tolerance`` (``e0_inner`` with
    *e_measure* ``'inner'``; the ball count still follows *e_target* as a whole-cell void ratio); if the friction
    reaches a bound of *knob_range* first, one more attempt is made there with *compaction_rate*
    times *fallback_rate_factor* (loose x3, dense /3).  The attempt nearest the target is kept.  Every attempt is a deterministic function of (seed, the previous
    attempts' results), so the whole sequence is reproducible from the seed.  The attempts, their
    knob values and void ratios are in ``spec.params['targeting']``; ``spec.timings['attempts']``
    and ``spec.timings['targeting_s']`` give their number and total time.
    """
    p = _parameters(state, n_balls, overrides)
    if not p['e_tolerance'] or p['max_attempts'] <= 1:
        spec = _prepare_once(cell, state, seed, n_balls, p)
        spec.timings['attempts'] = 1
    else:
        spec = _prepare_targeted(cell, state, seed, n_balls, p, verbose)
    _finish(spec)
    if verbose:
        print(spec, spec.timings)
    return spec


def _parameters(state, n_balls, overrides):
    """The preparation's parameters: :data:`DEFAULTS`, then the protocol of *state*, then *overrides*."""
    p = dict(DEFAULTS)
    p.update(PROTOCOLS[state])
    p.update(overrides)
    if p['psd'] is not None:  # plain lists: the parameters are saved with the scene as JSON
        p['psd'] = [[float(x) for x in row] for row in grading.check_psd(*p['psd'])]
    if 'e_tolerance' not in overrides and n_balls is not None:
        p['e_tolerance'] = None
    return p


def _prepare_targeted(cell, state, seed, n_balls, p, verbose):
    """:func:`prepare` with its void ratio targeted: the attempts of :func:`msflow.specimen_targeting.search`,
    each kept in memory (``O.saveTmp``), and the scene of the one nearest the target loaded again."""
    t0 = time.time()
    knob = p['target_knob']

    def attempt(k, q):
        spec = _prepare_once(cell, state, seed, n_balls, q)
        e_cell = void_ratio_cell(spec.cell, spec.ball_ids)
        e = e_cell if q['e_measure'] == 'cell' else void_ratio_inner(spec.cell, spec.ball_ids, spec.inner_margin)
        mark = 'msflow_attempt%d' % k
        O.saveTmp(mark)
        return spec, dict(attempt=k, knob=knob, value=q[knob], compaction_rate=q['compaction_rate'], e0=e, e0_cell=e_cell,
                          converged=bool(spec.converged),
                          total_s=spec.timings['total_s'], mark=mark, cell_info=spec.cell.info(),
                          timings=dict(spec.timings))

    spec, attempts, reason = targeting.search(p, attempt, verbose)
    best = targeting.best_of(attempts, p['e_target'])
    if best is not attempts[-1]:
        O.loadTmp(best['mark'])
        c = cells.restore(best['cell_info'])
        spec = Specimen(c, spec.ball_ids, seed, state, dict(p, n_balls=spec.n_balls, cell=cell))
        spec.converged = best['converged']
        spec.timings = dict(best['timings'])
        O.run(1, True)     # O.saveTmp keeps no forces: one step makes the wall stresses valid again
    spec.params[knob] = best['value']
    spec.params['compaction_rate'] = best['compaction_rate']
    spec.params['targeting'] = targeting.record(p, attempts, best, reason)
    spec.timings.update(attempts=len(attempts), chosen_attempt=best['attempt'],
                        targeting_s=time.time() - t0)
    return spec


def _finish(spec):
    spec.measure()
    spec.cell.set_reference()
    O.tags['msflow_specimen'] = json.dumps(spec.as_dict())


def _prepare_once(cell, state, seed, n_balls, p):
    """One preparation with parameters *p* (stages 1-4 of the module docstring); no measuring."""
    t0 = time.time()
    O.reset()
    rng = np.random.default_rng(seed)
    r0 = 0.5 * BALL_DIAMETER
    s, psd = p['size_spread'], p['psd']
    if n_balls is None:
        n_balls = _n_balls(p['e_target'], grading.mean_ball_volume(r0, s, psd))
    radii = grading.sample_radii(rng, n_balls, r0, s, psd)
    if psd is not None:  # the walls' stiffness is exact for the mean radius (module docstring)
        r0 = float(np.mean(radii))
    scale = p['scale'] or ((1.0 / (1.0 + p['e_target'])) / p['initial_fraction']) ** (1.0 / 3.0)
    mu = p['compaction_friction']
    wmat = wall_material(r0, p['compaction_wall_friction'])
    c, ce = cells.kind(cell).for_specimen(CELL_DIAMETER, CELL_HEIGHT, scale, wmat, KN, CONFINING,
                                          p['compaction_rate'], p['servo_gain'], p['servo_period'])
    pos = random_cloud(c, radii, rng)
    if s > 0 or psd is not None:
        mats = [ball_material(r, mu) for r in radii]
    else:
        mats = [ball_material(r0, mu)] * n_balls
    ids = O.bodies.append([utils.sphere(tuple(x), r, material=m) for x, r, m in zip(pos, radii, mats)])
    O.engines = engines(ce, p['gravity'])
    O.dt = p['dt_factor'] * utils.PWaveTimeStep()
    spec = Specimen(c, ids, seed, state, dict(p, n_balls=n_balls, cell=cell))
    spec.timings['build_s'] = time.time() - t0
    t1 = time.time()
    O.engines[-1].damping = p['compaction_damping']
    n1, ok1 = run_until(c, 2 * p['tol_stress'], 5 * p['tol_unbalanced'], p['max_steps'])
    O.engines[-1].damping = 0.7
    spec.timings.update(compaction_steps=n1, compaction_s=time.time() - t1)
    t2 = time.time()
    set_friction(FRICTION)
    n2, ok2 = run_until(c, p['tol_stress'], p['tol_unbalanced'], p['max_steps'])
    spec.timings.update(settle_steps=n2, settle_s=time.time() - t2, total_s=time.time() - t0)
    # converged: the final state is at rest at the confining stress (stage 4's criteria); the
    # compaction stage's looser criteria may run out of steps at high friction without harm
    spec.converged = ok2
    spec.timings['compaction_converged'] = ok1
    return spec


def save(spec, path):
    """Save the scene (with the specimen description in ``O.tags['msflow_specimen']``) to *path*."""
    O.tags['msflow_specimen'] = json.dumps(spec.as_dict())
    O.save(path)


def load(path):
    """Load a scene saved by :func:`save` and return its :class:`Specimen` (its cell re-attached)."""
    O.load(path)
    d = json.loads(O.tags['msflow_specimen'])
    c = cells.restore(d['cell'])
    spec = Specimen(c, d['ball_ids'], d['seed'], d['state'], d['params'])
    for k in ('e0_cell', 'e0_inner', 'inner_margin', 'timings'):
        setattr(spec, k, d[k])
    return spec
