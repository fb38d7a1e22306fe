"""A one-dimensional consolidation in YADE (issue 12's scene): a column of balls in a box, laterally
confined, the top wall drained and stress-controlled, every other wall closed.

The column: *n* balls of the paper's size (radius 5 mm, ks/kn 0.5, 2570 kg/m3) from ``makeCloud``
in ``aabbWalls`` (2 mm thick) twice as tall as wide, brought to the confining stress by a
:yref:`TriaxialStressController` moving all six walls (friction 0.3 while compacting, then the paper's 0.6;
YADE's damping 0.7; half the P-wave step), with contacts a hundredth of the paper's (kn = 5x10^4.5 N/m), so that
its constrained modulus at 10 kPa (about 0.3 MPa, a loose sand's) lets a 1 kPa step strain it well beyond the
strain measure's grain-scale noise (about 3e-5: with the paper's contacts, M = 30 MPa, a step of 1 kPa strains
it by as little), then left with the lateral walls and the bottom held and the top
wall under stress control: an oedometer. :func:`constrainedModulus` measures the skeleton's tangent modulus
M by a dry load step; :func:`loadStep` raises the top wall's stress with the fluid engine in the scene, and
:func:`slab` reads the pressures near the closed bottom, where Terzaghi's curve is steepest in time.
"""
import math
import os
import time

import numpy as np
from yade import O, pack, utils
from yade.wrapper import (Bo1_Box_Aabb, Bo1_Sphere_Aabb, ForceResetter, Ig2_Box_Sphere_ScGeom, Ig2_Sphere_Sphere_ScGeom,
                          InsertionSortCollider, InteractionLoop, Ip2_FrictMat_FrictMat_FrictPhys,
                          Law2_ScGeom_FrictPhys_CundallStrack, NewtonIntegrator, TriaxialStressController)

from . import specimen

RADIUS = 0.005
#: Contact stiffness [N/m]: a hundredth of the paper's (see the module docstring).
KN = specimen.KN / 100
THICKNESS = 0.002


def build(nBalls=1000, seed=1, confining=10e3, aspect=2.0, kn=KN, maxSteps=300000, progress=None):
    """The consolidated column in a fresh scene, as an oedometer (see :func:`oedometer`); returns the controller.
    *progress*, if given, is called with a line of text every 20,000 steps."""
    O.reset()
    side = (nBalls * 4 / 3 * math.pi * RADIUS**3 / 0.2 / aspect) ** (1 / 3)
    balls = specimen.ball_material(RADIUS, 0.3, kn=kn)
    walls = specimen.wall_material(RADIUS, 0.0, kn=kn)
    ids = [O.bodies.append(w) for w in utils.aabbWalls([(0, 0, 0), (side, aspect * side, side)], thickness=THICKNESS,
                                                        material=walls)]
    sp = pack.SpherePack()
    sp.makeCloud((0, 0, 0), (side, aspect * side, side), rMean=RADIUS, num=nBalls, seed=seed)
    sp.toSimulation(material=balls)
    tsc = TriaxialStressController(wall_left_id=ids[0], wall_right_id=ids[1], wall_bottom_id=ids[2], wall_top_id=ids[3],
                                   wall_back_id=ids[4], wall_front_id=ids[5], thickness=THICKNESS, stressMask=7,
                                   goal1=-confining, goal2=-confining, goal3=-confining, internalCompaction=False,
                                   max_vel=0.5, label="oedometer")
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                                 [Law2_ScGeom_FrictPhys_CundallStrack()]),
                 tsc, NewtonIntegrator(damping=0.7, label="newton")]
    O.dt = 0.5 * utils.PWaveTimeStep()
    while O.iter < maxSteps:
        O.run(1000, True)
        if progress and O.iter % 20000 == 0:
            progress(f"building the column: step {O.iter}, mean stress {-tsc.meanStress:.4g} Pa, unbalanced force "
                     f"{utils.unbalancedForce():.3g}")
        if abs(tsc.meanStress + confining) < 0.01 * confining and utils.unbalancedForce() < 0.01:
            break
    specimen.set_friction(0.6, 0.0)
    O.run(2000, True)
    return oedometer(tsc)


def measured(folder, nBalls=1000, seed=1, kn=KN, step=1e3):
    """The column of *nBalls* balls (*seed*, contacts *kn*) in the scene, loaded from *folder* or built and saved
    there the first time, kept as ``O.saveTmp('column')``; returns its constrained modulus M [Pa], measured by a
    dry step of *step* [Pa] on a copy (the scene is the saved column again afterwards). The scripts' common start."""
    path = os.path.join(folder, f"column-{nBalls}-{seed}-kn{kn:.3g}.yade.gz")
    if os.path.exists(path):
        O.load(path)
    else:
        os.makedirs(folder, exist_ok=True)
        t = time.time()
        build(nBalls, seed, kn=kn, progress=lambda line: print(line, flush=True))
        O.save(path)
        print(f"built the column in {time.time() - t:.0f} s: {path}", flush=True)
    O.saveTmp("column")
    modulus = constrainedModulus(controller(), step)
    O.loadTmp("column")
    return modulus


def controller():
    return next(e for e in O.engines if isinstance(e, TriaxialStressController))


def cell(tsc):
    """The column as a :class:`msflow.cells.BoxCell` (its measures, and its fluid-aware servo)."""
    from .cells import BoxCell
    c = BoxCell(label=tsc.label, build=False, thickness=THICKNESS)
    c.wall_ids = [tsc.wall_left_id, tsc.wall_right_id, tsc.wall_bottom_id, tsc.wall_top_id, tsc.wall_back_id,
                  tsc.wall_front_id]
    c.bottom_id, c.top_id = tsc.wall_bottom_id, tsc.wall_top_id
    return c


def oedometer(tsc):
    """Lateral walls and the bottom held still, the top wall alone keeping the axial stress goal2."""
    tsc.stressMask = 2
    tsc.goal1 = tsc.goal3 = 0.0
    tsc.wall_bottom_activated = False
    O.bodies[tsc.wall_bottom_id].state.vel = (0, 0, 0)
    return tsc


def newton():
    return next(e for e in O.engines if isinstance(e, NewtonIntegrator))


def ballIds():
    return [b.id for b in O.bodies if b.shape.__class__.__name__ == "Sphere"]


def height(tsc):
    """Distance between the inner faces of the bottom and top walls [m]."""
    return (O.bodies[tsc.wall_top_id].state.pos[1] - O.bodies[tsc.wall_bottom_id].state.pos[1]) - THICKNESS


def porosity(tsc):
    ball = sum(4 / 3 * math.pi * O.bodies[i].shape.radius**3 for i in ballIds())
    return 1.0 - ball / (tsc.width * tsc.height * tsc.depth)


def loadStep(tsc, step):
    """Raise the top wall's stress by *step* [Pa] (compression positive)."""
    tsc.goal2 -= step


def constrainedModulus(tsc, step, steps=20000, damping=0.7):
    """The skeleton's tangent constrained modulus M [Pa]: step / the column's axial strain after a dry load
    step of *steps* DEM steps with *damping* (the scene is changed: load it again afterwards)."""
    newton().damping = damping
    h0 = height(tsc)
    loadStep(tsc, step)
    O.run(steps, True)
    return step / ((h0 - height(tsc)) / h0)


def slab(fluid, tsc, fraction=0.1):
    """Volume-weighted mean pressure [Pa] of the balls whose centres are in the bottom *fraction* of the
    column, and the depth (from the drained top, over the height) of that slab's middle."""
    bottom = O.bodies[tsc.wall_bottom_id].state.pos[1] + 0.5 * THICKNESS
    h = height(tsc)
    ids = [i for i in ballIds() if O.bodies[i].state.pos[1] - bottom < fraction * h]
    p = fluid.pressures()[ids]
    w = np.array([O.bodies[i].shape.radius for i in ids]) ** 3
    return float(np.dot(w, p) / w.sum()), 1.0 - 0.5 * fraction
