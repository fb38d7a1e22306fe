"""The contact law's materials of msflow's specimens: YADE :yref:`FrictMat` parameters that give the
reference paper's contact stiffnesses and friction (its Table 1), and the friction's changes between the
stages of a preparation (:mod:`msflow.specimen`) and the shear (:mod:`msflow.triaxial`).

Contact stiffness.  YADE 2023.02a's :yref:`Ip2_FrictMat_FrictMat_FrictPhys` computes
``kn = 2 E1 R1 E2 R2 / (E1 R1 + E2 R2)`` and ``ks = 2 E1 R1 v1 E2 R2 v2 / (E1 R1 v1 + E2 R2 v2)``
(E = ``young``, v = ``poisson``, R = ``refR1``/``refR2`` of the contact geometry).  For
sphere-sphere and box-sphere contacts R is the sphere radius (for box-sphere both R1 and R2 are
the sphere's; a facet-sphere contact would use R1 = twice the sphere radius).  So a ball of radius
r gets ``young = kn/r`` and ``poisson = ks/kn = 0.5``, which gives exactly ``kn`` and ``ks = kn/2``
for every ball-ball pair, whatever the radii; box walls get ``young = kn/r_mean`` which is exact
for monodisperse balls (with a size spread s the ball-wall kn is within +-s/2 of kn).
:func:`contact_stiffness_check` measures it on live contacts.
"""
import math

from yade import O
from yade.wrapper import FrictMat

from .paper import PAPER_NORMAL_STIFFNESS

#: Ball density [kg/m^3], contact stiffnesses [N/m] and friction of the paper's Table 1.
BALL_DENSITY = 2570.0
KN = PAPER_NORMAL_STIFFNESS
KS_OVER_KN = 0.5
FRICTION = 0.6


def ball_material(radius, friction, kn=KN, ks_over_kn=KS_OVER_KN, density=BALL_DENSITY):
    """Append and return the id of a :yref:`FrictMat` giving exactly *kn*, *ks* with any ball."""
    return O.materials.append(FrictMat(young=kn / radius, poisson=ks_over_kn, density=density,
                                       frictionAngle=math.atan(friction), label=''))


def wall_material(mean_radius, friction, kn=KN, ks_over_kn=KS_OVER_KN):
    """Append and return the id of the :yref:`FrictMat` of box walls (exact for radius *mean_radius*)."""
    return O.materials.append(FrictMat(young=kn / mean_radius, poisson=ks_over_kn, density=0.0,
                                       frictionAngle=math.atan(friction), label='walls'))


def set_friction(mu, wall_mu=None):
    """Set the friction coefficient of every material and existing contact to *mu*, except the
    wall material and ball-wall contacts, which get *wall_mu* (default: *mu*).  YADE's
    :yref:`Ip2_FrictMat_FrictMat_FrictPhys` uses the smaller of the two materials' angles."""
    wall_mu = mu if wall_mu is None else wall_mu
    walls = set()
    for m in O.materials:
        m.frictionAngle = math.atan(wall_mu if m.label == 'walls' else mu)
    for b in O.bodies:
        if b.material.label == 'walls':
            walls.add(b.id)
    for i in O.interactions:
        if i.isReal:
            w = i.id1 in walls or i.id2 in walls
            i.phys.tangensOfFrictionAngle = min(mu, wall_mu) if w else mu


def set_lateral_friction(cell, mu):
    """Give the lateral wall of *cell* (everything but its two platens) its own friction *mu*: a copy of
    the wall material labelled 'lateral walls', and the same coefficient on its existing contacts (the
    platens keep theirs).  A rigid lateral wall with friction carries axial load by shear, as a silo
    does; a laboratory membrane deforms with the soil and carries none."""
    lateral = [i for i in cell.wall_ids if i not in (cell.top_id, cell.bottom_id)]
    base = O.bodies[lateral[0]].material
    m = O.materials.append(FrictMat(young=base.young, poisson=base.poisson, density=base.density,
                                    frictionAngle=math.atan(mu), label='lateral walls'))
    for i in lateral:
        O.bodies[i].material = O.materials[m]
    ids = set(lateral)
    for i in O.interactions:
        if i.isReal and (i.id1 in ids or i.id2 in ids):
            i.phys.tangensOfFrictionAngle = min(mu, FRICTION)
    return m


def contact_stiffness_check():
    """(kn min, kn max, ks/kn min, ks/kn max) over the real contacts [N/m], [-]."""
    kn = [i.phys.kn for i in O.interactions if i.isReal]
    r = [i.phys.ks / i.phys.kn for i in O.interactions if i.isReal]
    return min(kn), max(kn), min(r), max(r)
