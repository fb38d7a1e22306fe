"""Stress and contact measures of a specimen in a :mod:`msflow.cells` cell (compression positive).

* :func:`love_weber` -- average stress tensor of the solid, from contact forces, over the cell
  volume: ``sigma = -1/V sum_balls sum_contacts f (x) (x_c - x_b)``, symmetrized, where *f* is
  the contact force on ball *b* at contact point *x_c*.  Ball-wall contacts are included (each
  with its ball's branch vector), so that the sum is the stress carried by the solid skeleton in
  the whole cell; in static equilibrium it then equals the boundary average of the wall
  tractions, wall friction included.  Measured on a consolidated box specimen (walls with
  friction 0.6): the mean agrees with the wall stresses to <10 %, but sigma_yy is ~12 % below the
  platen stress because the side walls carry vertical shear (tests/yade/test_specimen.py).  With ``include_walls=False`` only ball-ball
  contacts count, with branch vectors centre to centre: the classical Love-Weber sum, which
  misses the half-balls cut by the boundary and under-reads by the wall fraction.
* :func:`coordination_number`, :func:`max_normal_force`, :func:`boundary_mean_stress` (the stress the
  boundary puts on the specimen, pore forces and wall friction included).
"""

import numpy as np
from yade import O

from .scene_bodies import boxInnerFace


def _ball_mask(ball_ids):
    m = np.zeros(len(O.bodies), dtype=bool)
    m[np.asarray(list(ball_ids), dtype=int)] = True
    return m


def love_weber(volume, ball_ids, include_walls=True):
    """Average effective (contact) stress tensor [Pa], 3x3 numpy array, compression positive.

    :param float volume: volume to average over [m^3], normally ``cell.volume()``.
    :param ball_ids: ids of the balls of the specimen.
    :param bool include_walls: include ball-wall contacts (see the module docstring).
    """
    ball = _ball_mask(ball_ids)
    s = np.zeros((3, 3))
    for i in O.interactions:
        if not i.isReal:
            continue
        b1, b2 = ball[i.id1], ball[i.id2]
        if not (b1 or b2) or (not include_walls and not (b1 and b2)):
            continue
        f = np.array(i.phys.normalForce + i.phys.shearForce)   # force on id2, by id1
        if b1 and b2:
            branch = np.array(O.bodies[i.id2].state.pos - O.bodies[i.id1].state.pos)
            s += np.outer(f, branch)
        else:
            c = np.array(i.geom.contactPoint)
            if b2:      # force f on ball id2: minus f (x) (x_c - x_2)
                s -= np.outer(f, c - np.array(O.bodies[i.id2].state.pos))
            else:       # force -f on ball id1
                s += np.outer(f, c - np.array(O.bodies[i.id1].state.pos))
    s /= volume
    return 0.5 * (s + s.T)


def mean_stress(tensor):
    """Mean stress trace/3 of a stress tensor [Pa]."""
    return float(np.trace(tensor)) / 3.0


def coordination_number(ball_ids, include_walls=True):
    """Contacts per ball: (2 x ball-ball + ball-wall contacts) / balls (ball-wall terms only if
    *include_walls*).  In a cell five balls wide about half the balls touch a wall, so ball-wall
    contacts are counted by default."""
    ball = _ball_mask(ball_ids)
    n = 0
    for i in O.interactions:
        if i.isReal:
            k = int(ball[i.id1]) + int(ball[i.id2])
            if k == 2 or (k == 1 and include_walls):
                n += k
    return n / float(len(ball_ids))


def max_normal_force(ball_ids=None, include_walls=True):
    """Largest normal contact force magnitude [N] (ball-ball and, if *include_walls*, ball-wall)."""
    ball = _ball_mask(ball_ids) if ball_ids is not None else None
    fmax = 0.0
    for i in O.interactions:
        if not i.isReal:
            continue
        if ball is not None:
            k = int(ball[i.id1]) + int(ball[i.id2])
            if k == 0 or (k == 1 and not include_walls):
                continue
        fmax = max(fmax, i.phys.normalForce.norm())
    return fmax


#: Column names of history.csv, in order.
def _inner_face_point(body_id, centre):
    """The point of the inner face plane of box wall *body_id* nearest to *centre*."""
    b = O.bodies[body_id]
    n, offset = boxInnerFace(b, centre)
    face = np.array(b.state.pos) + offset
    return centre + np.dot(face - centre, n) * n


def boundary_mean_stress(cell, ball_ids, wall_forces=None):
    """Mean total stress [Pa] of the specimen from what its boundary does to it (compression positive):
    ``p = -1/(3V) sum f . (x - x0)`` over the forces *f* the walls put on the specimen at points *x*
    (x0 the cell's centre): the wall-ball contact forces at their contact points, friction included, and
    the reaction to each wall's pore force (*wall_forces*: body id -> force the fluid puts on the wall)
    at the point of the wall's inner face nearest x0.

    This is the boundary average of the stress, which holds whatever the wall friction does to the
    platens (with the paper's wall friction the side walls of a cell five balls wide carry much of
    the axial load, so one platen's stress is not the specimen's).  In static equilibrium and without
    fluid it equals :func:`love_weber`'s mean with wall contacts; with fluid, their difference is what
    Terzaghi's principle says is the pore pressure."""
    lo, hi = cell.bounds()
    x0 = 0.5 * (np.asarray(lo) + np.asarray(hi))
    ball = _ball_mask(ball_ids)
    total = 0.0
    for i in O.interactions:
        if not i.isReal or ball[i.id1] == ball[i.id2]:
            continue
        f = np.array(i.phys.normalForce + i.phys.shearForce)   # on id2, by id1
        if ball[i.id1]:
            f = -f                                             # on the ball id1, by the wall id2
        total += np.dot(f, np.array(i.geom.contactPoint) - x0)
    for wid, force in (wall_forces or {}).items():
        total -= np.dot(np.asarray(force), _inner_face_point(wid, x0) - x0)
    return -total / (3.0 * cell.volume())
