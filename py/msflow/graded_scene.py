"""A graded box as a YADE user builds one, and its undrained isotropic compression (issue 11's scene).

Six ``aabbWalls`` (2 mm thick) round a ``makeCloud(rMean, rRelFuzz)``, grown to 20 kPa by
``TriaxialStressController(internalCompaction=True)`` with the paper's contact stiffness (kn = E r with
one E for all, so a pair's kn follows its radii), friction 0.6 (or none while growing: ``dense``), YADE's
default damping 0.7 and half the P-wave time step. The growth stops on the stress alone, as a user's script
does, so the box is left agitated (balls moving at up to metres per second): the state in which fine balls
of a graded packing rattle in their cages. Then the walls move in at a constant rate while the fluid
engine runs, and :func:`summary` compares the pressures with M ev.

This box is no packing: on these stiff contacts the controller's radius steps (1.005 then 1.002 per step)
are 160 to 400 contact overlaps of 20 kPa, so it never settles. The boxes it leaves start the compression
at no contact at all (doc/notes/graded-grown.md, doc/method.md section 9), and the engine warns of it. For
a graded packing at rest, see ``scripts/graded_isotropic_check.py --start relaxed``.
"""
import math

import numpy as np
from yade import O, pack, utils
from yade.wrapper import (Bo1_Box_Aabb, Bo1_Sphere_Aabb, ForceResetter, FrictMat, Ig2_Box_Sphere_ScGeom,
                          Ig2_Sphere_Sphere_ScGeom, InsertionSortCollider, InteractionLoop, Ip2_FrictMat_FrictMat_FrictPhys,
                          Law2_ScGeom_FrictPhys_CundallStrack, NewtonIntegrator, Sphere, TriaxialStressController)

from .specimen import BALL_DENSITY, KN

R_MEAN = 0.0025   # mean radius of the cloud [m]
CONFINING = 20e3  # [Pa]


def build(fuzz, seed=1, side=0.06, dense=False, max_steps=400000):
    """The grown graded box in a fresh scene; returns the ball ids."""
    O.reset()
    young = KN / R_MEAN
    O.materials.append(FrictMat(young=young, poisson=0.5, density=BALL_DENSITY, frictionAngle=math.atan(0.6), label="balls"))
    O.materials.append(FrictMat(young=young, poisson=0.5, density=0, frictionAngle=0, label="walls"))
    walls = [O.bodies.append(w) for w in utils.aabbWalls([(0, 0, 0), (side, side, side)], thickness=0.002, material="walls")]
    sp = pack.SpherePack()
    sp.makeCloud((0, 0, 0), (side, side, side), rMean=R_MEAN, rRelFuzz=fuzz, seed=seed)
    ball_ids = sp.toSimulation(material="balls")
    tsc = TriaxialStressController(internalCompaction=True, goal1=-CONFINING, goal2=-CONFINING, goal3=-CONFINING,
                                   stressMask=7, maxMultiplier=1.005, finalMaxMultiplier=1.002, thickness=0.002,
                                   wall_left_id=walls[0], wall_right_id=walls[1], wall_bottom_id=walls[2],
                                   wall_top_id=walls[3], wall_back_id=walls[4], wall_front_id=walls[5], label="tsc")
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                                 [Law2_ScGeom_FrictPhys_CundallStrack()]),
                 tsc, NewtonIntegrator(damping=0.7, label="newton")]
    O.dt = 0.5 * utils.PWaveTimeStep()
    if dense:
        O.materials[0].frictionAngle = 0.0
    while O.iter < max_steps:
        O.run(1000, True)
        if abs(tsc.meanStress + CONFINING) < 0.01 * CONFINING and utils.unbalancedForce() < 0.01:
            break
    if dense:  # the paper's friction back for the fluid stage
        O.materials[0].frictionAngle = math.atan(0.6)
        for i in O.interactions:
            if i.isReal:
                i.phys.tangensOfFrictionAngle = 0.6
    tsc.internalCompaction = False
    return list(ball_ids)


def ball_ids():
    return [b.id for b in O.bodies if isinstance(b.shape, Sphere)]


def controller():
    return next(e for e in O.engines if isinstance(e, TriaxialStressController))


def box_volume():
    tsc = controller()
    return tsc.width * tsc.height * tsc.depth


def porosity(ids):
    r = np.array([O.bodies[i].shape.radius for i in ids])
    return 1.0 - float(np.sum(4.0 / 3.0 * math.pi * r**3)) / box_volume()


def compress(fluid, strain=0.0059, rate=0.5, chunk=20, after=None):
    """Put *fluid* (None: a dry run), and the engine *after* if given, before NewtonIntegrator and move the
    six walls in at the volumetric strain rate *rate* [1/s] (the controller steers them by strain rate)
    until the box has strained by *strain*; returns the box's volumetric strain (compression positive)."""
    tsc = controller()
    tsc.stressMask = 0
    tsc.goal1 = tsc.goal2 = tsc.goal3 = -rate / 3
    engines = list(O.engines)
    k = [j for j, e in enumerate(engines) if isinstance(e, NewtonIntegrator)][0]
    engines[k:k] = [e for e in (fluid, after) if e is not None]
    O.engines = engines
    O.run(1, True)
    v0 = box_volume()
    while (v0 - box_volume()) / v0 < strain:
        O.run(chunk, True)
    return (v0 - box_volume()) / v0


def positions(ids):
    """The balls' positions by id, to measure their travel from (:func:`longest_travel`)."""
    return {i: O.bodies[i].state.pos for i in ids}


def longest_travel(ids, start):
    """The longest distance [m] a ball of *ids* is from its position in *start* (:func:`positions`): a ball driven
    through its cage by its pore force travels millimetres where a compression's walls move 0.09 mm."""
    return max((O.bodies[i].state.pos - start[i]).norm() for i in ids)


def contacts_per_ball(ids):
    """Ball-ball contacts per ball (twice the real interactions between two of *ids*, over their count): a
    frictional packing at rest has about 4 to 6, a cloud of balls flying about next to none."""
    ball = set(ids)
    return 2.0 * sum(1 for i in O.interactions if i.isReal and i.id1 in ball and i.id2 in ball) / len(ids)


def summary(fluid, ids, ev, modulus):
    """How the spheres' pressures compare with *modulus* x ev: their mean weighted by ball volume (r^3, as
    the engine's meanPressure() weighs them) over it, the plain mean over it, the spread (largest distance of a
    sphere's pressure from it, in units of it) and the share of spheres within 50 % of it; the same spread
    and share for the interior spheres (no wall member) and the wall spheres apart (``interior`` and ``wall``,
    each (count, spread, share)), since the largest distances sit at the walls."""
    p = fluid.pressures()[ids]
    w = np.array([O.bodies[i].shape.radius for i in ids]) ** 3
    expected = modulus * ev
    dev = np.abs(p - expected) / expected
    wall_start = np.asarray(fluid._core.links()[5])
    flag = np.zeros(len(O.bodies), dtype=bool)  # the core's links are in its own ball order
    flag[np.asarray(fluid._bodies.ballIds)] = (wall_start[1:] - wall_start[:-1]) > 0
    at_wall = flag[np.asarray(ids)]

    def part(mask):
        return (int(mask.sum()), float(dev[mask].max()) if mask.any() else float("nan"),
                float(np.mean(dev[mask] < 0.5)) if mask.any() else float("nan"))
    return dict(mean=float(np.dot(w, p) / w.sum()) / expected, plainMean=float(p.mean()) / expected,
                spread=float(dev.max()), within=float(np.mean(dev < 0.5)),
                minimum=float(p.min()), maximum=float(p.max()), expected=expected,
                interior=part(~at_wall), wall=part(at_wall))
