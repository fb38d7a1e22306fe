"""A dry box specimen for benchmarks: balls of the paper (radius 5 mm, kn = 5x10^6.5 N/m, ks = kn/2,
density 2570 kg/m3) consolidated by six walls to 20 kPa, then given the paper's friction 0.6."""
import math
import time

from yade import O, pack, utils
from yade.wrapper import (Bo1_Box_Aabb, Bo1_Sphere_Aabb, ForceResetter, FrictMat, Ig2_Box_Sphere_ScGeom,
                          Ig2_Sphere_Sphere_ScGeom, InsertionSortCollider, InteractionLoop, Ip2_FrictMat_FrictMat_FrictPhys,
                          Law2_ScGeom_FrictPhys_CundallStrack, NewtonIntegrator, TriaxialStressController)

from .paper import PAPER_NORMAL_STIFFNESS

RADIUS, DENSITY, KN = 0.005, 2570.0, PAPER_NORMAL_STIFFNESS
DEM_DT = 0.3 * math.sqrt(DENSITY * 4 / 3 * math.pi * RADIUS**3 / KN)
GROWN_CLOUD = 0.25  # the solid fraction of a grown box's cloud (consolidatedBox)


def consolidatedBox(nBalls=2000, seed=1, maxSeconds=240, maxSteps=None, rRelFuzz=0.0, start="cloud", progress=None,
                    friction=0.6):
    """Build the box in a fresh scene; return (controller, ball count). The balls (radii uniform in
    RADIUS x (1 +- rRelFuzz), as makeCloud draws them) are placed as a cloud of solid fraction 0.15
    (*start* 'cloud'), or as the core's relaxed random packing of solid fraction 0.58 ('relaxed': a packing from
    the first step, which a few thousand steps load to 20 kPa where a cloud takes hundreds of thousands), and
    compacted without friction by the walls until the mean stress is within 1% of
    20 kPa and the unbalanced force below 0.01 (or maxSeconds of wall time, or maxSteps steps, whichever
    comes first), then given friction *friction* (the paper's 0.6) and 2,000 steps. Or ('grown') the box is
    prepared as many YADE users prepare theirs: a makeCloud of solid fraction GROWN_CLOUD whose radii
    TriaxialStressController grows (internalCompaction) with friction *friction* from the start until the same
    criterion holds, the walls then taking over for the 2,000 steps; the balls end near RADIUS. With
    maxSeconds=math.inf the box is the same on every machine; a wall-time bound makes it depend on the
    machine's speed. *progress*, if given, is called as progress(line) every 1,000 steps (a 100,000-ball box
    takes most of an hour)."""
    if start not in ("cloud", "relaxed", "grown"):
        raise ValueError(f"start: 'cloud', 'relaxed' or 'grown', not {start!r}")
    O.reset()
    phi = 0.15 if start == "cloud" else 0.58
    side = (nBalls * 4 / 3 * math.pi * RADIUS**3 * (1 + rRelFuzz**2) / phi) ** (1 / 3)
    grown = start == "grown"
    mat = O.materials.append(FrictMat(young=KN / RADIUS, poisson=0.5, density=DENSITY,
                                      frictionAngle=math.atan(friction) if grown else 0.0))
    O.bodies.append(utils.aabbWalls([(0, 0, 0), (side, side, side)], thickness=0, material=mat))
    sp = pack.SpherePack()
    if start == "cloud":
        sp.makeCloud((0, 0, 0), (side, side, side), rMean=RADIUS, rRelFuzz=rRelFuzz, num=nBalls, seed=seed)
    elif grown:  # radii (GROWN_CLOUD / 0.58)^(1/3) of the final ones, which the growth restores
        sp.makeCloud((0, 0, 0), (side, side, side), rMean=RADIUS * (GROWN_CLOUD / phi) ** (1 / 3), rRelFuzz=rRelFuzz,
                     num=nBalls, seed=seed)
    else:
        import numpy as np
        from msflow import _core
        pos, radii, _ = _core.relaxedPacking(nBalls, np.zeros(3), np.full(3, side), RADIUS, rRelFuzz, seed, 300)
        for x, r in zip(pos, radii):
            sp.add(tuple(float(c) for c in x), float(r))
    sp.toSimulation(material=mat)
    triax = TriaxialStressController(thickness=0, stressMask=7, internalCompaction=False, goal1=-2e4, goal2=-2e4,
                                     goal3=-2e4, max_vel=0.5, label="triax")
    if grown:  # radii grow at every step by at most 5e-5 (0.25 um, about two contact overlaps at 20 kPa: faster
        # growth shoots balls through the walls), in proportion to the stress still missing, and by a tenth of
        # that once the stress has been reached
        triax.internalCompaction, triax.radiusControlInterval = True, 1
        triax.maxMultiplier, triax.finalMaxMultiplier = 1 + 5e-5, 1 + 5e-6
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                                 [Law2_ScGeom_FrictPhys_CundallStrack()]),
                 triax, NewtonIntegrator(damping=0.7)]
    O.dt = DEM_DT
    start = time.perf_counter()
    while time.perf_counter() - start < maxSeconds and (maxSteps is None or O.iter < maxSteps):
        O.run(1000, True)
        unbalanced = utils.unbalancedForce()
        if progress is not None:
            progress(f"box of {len(sp)} balls: step {O.iter}{f' of {maxSteps}' if maxSteps else ''}, mean stress "
                     f"{-triax.meanStress:.0f} Pa, unbalanced force {unbalanced:.3f}, {time.perf_counter() - start:.0f} s")
        if abs(triax.meanStress + 2e4) < 0.01 * 2e4 and unbalanced < 0.01:
            break
    triax.internalCompaction = False
    O.materials[mat].frictionAngle = math.atan(friction)
    utils.setContactFriction(math.atan(friction))
    O.run(2000, True)
    return triax, len(sp)


def startShear(triax, velocity=0.01):
    """Axial (y) compression at ``velocity`` [m/s] of the top wall; the lateral walls keep 20 kPa."""
    triax.stressMask = 5
    triax.goal2 = -velocity / triax.height


