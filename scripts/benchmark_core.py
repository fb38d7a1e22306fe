"""Cost of the msflow core per sphere per fluid update, against a dry YADE DEM step, in one run.

Run single-threaded on an idle machine:

    OMP_NUM_THREADS=1 yade -n -j1 -x scripts/benchmark_core.py [--sizes 1000,10000,100000] [--updates 20]

Prints, for each size, the median wall time of one coupled fluid update (membership, strain fit, pressure,
Darcy, forces) per sphere at a sand-like packing (relaxed random packing, solid fraction 0.58, radius 5 mm,
six walls, the paper's fluid parameters, one DEM step per update); then the cost of one dry DEM step per
ball of a consolidated 2,000-ball box under triaxial shear in this same process, and the ratios.
"""
import argparse
import json
import math
import sys
import time

import numpy as np

import msflow
from msflow import _core

RADIUS, PHI, DENSITY = 0.005, 0.58, 2570.0
KN = 5.0 * 10**6.5
DEM_DT = 0.3 * math.sqrt(DENSITY * 4 / 3 * math.pi * RADIUS**3 / KN)  # a typical stable DEM step for these balls


def box_planes(side):
    lo, hi = np.zeros(3), np.full(3, side)
    points = np.array([lo, hi, lo, hi, lo, hi])
    normals = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    return points, normals


def core_cost(n, updates, seed=1):
    side = (n * 4 / 3 * math.pi * RADIUS**3 / PHI) ** (1 / 3)
    pos, radii, _ = _core.relaxedPacking(n, np.zeros(3), np.full(3, side), RADIUS, 0.0, seed, 300)
    points, normals = box_planes(side)
    core = msflow.FluidCore()
    core.setBalls(pos, radii)
    core.setWalls(planes=(points, normals))
    rng = np.random.default_rng(seed)
    centre = np.full(3, side / 2)
    rate = 1e-6  # compressive strain per update, about the paper's loading
    times, stages = [], []
    for k in range(updates + 1):
        pos = centre + (1 - rate) * (pos - centre) + rng.normal(0, 1e-4 * RADIUS, pos.shape)
        points = centre + (1 - rate) * (points - centre)
        t0 = time.perf_counter()
        core.step(pos, DEM_DT, points)
        elapsed = time.perf_counter() - t0
        if k:  # the first update builds the cell grid and measures the network's disorder
            times.append(elapsed)
            d = core.diagnostics()
            stages.append([d["timeMembership"], d["timeStrainFit"], d["timePressure"], d["timeDarcy"], d["timeForces"]])
    d = core.diagnostics()
    share = np.median(np.array(stages), axis=0)
    return {"n": n, "perSphere_us": 1e6 * float(np.median(times)) / n, "stages_us": (1e6 * share / n).tolist(),
            "meanLinks": d["meanLinks"], "substeps": d["substeps"], "rebuilds": d["membershipRebuilds"]}


def dry_dem_cost(n_balls=2000, steps=400):
    """One dry DEM step per ball: a box of n balls consolidated to 20 kPa, then sheared at constant strain rate.

    makeCloud places as many of the n balls as fit in a cloud of solid fraction 0.3 (about 1,700 of 2,000)."""
    from yade import O, pack, utils
    from yade.wrapper import (ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb, Bo1_Box_Aabb, InteractionLoop,
                              Ig2_Sphere_Sphere_ScGeom, Ig2_Box_Sphere_ScGeom, Ip2_FrictMat_FrictMat_FrictPhys,
                              Law2_ScGeom_FrictPhys_CundallStrack, NewtonIntegrator, TriaxialStressController, FrictMat)
    O.reset()
    side = (n_balls * 4 / 3 * math.pi * RADIUS**3 / 0.3) ** (1 / 3)
    mat = O.materials.append(FrictMat(young=KN / RADIUS, poisson=0.5, frictionAngle=0.0, density=DENSITY))
    O.bodies.append(utils.aabbWalls([(0, 0, 0), (side, side, side)], thickness=0, material=mat))
    sp = pack.SpherePack()
    sp.makeCloud((0, 0, 0), (side, side, side), rMean=RADIUS, rRelFuzz=0, num=n_balls, seed=1)
    sp.toSimulation(material=mat)
    # Frictionless compaction by the walls to the confining stress, then the paper's friction 0.6.
    triax = TriaxialStressController(thickness=0, stressMask=7, internalCompaction=False, goal1=-2e4, goal2=-2e4,
                                     goal3=-2e4, max_vel=0.5)
    newton = NewtonIntegrator(damping=0.7)
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                                 [Law2_ScGeom_FrictPhys_CundallStrack()]),
                 triax, newton]
    O.dt = DEM_DT
    start = time.perf_counter()
    while time.perf_counter() - start < 240:
        O.run(1000, True)
        if abs(triax.meanStress + 2e4) < 0.01 * 2e4 and utils.unbalancedForce() < 0.01:
            break
    O.materials[mat].frictionAngle = math.atan(0.6)
    utils.setContactFriction(math.atan(0.6))
    O.run(2000, True)
    consolidated = triax.meanStress
    contacts = sum(1 for i in O.interactions if i.isReal)
    triax.stressMask = 5
    triax.goal2 = -0.01 / side  # axial strain rate of 0.01 m/s over the box
    O.run(100, True)
    t0 = time.perf_counter()
    O.run(steps, True)
    per_ball = (time.perf_counter() - t0) / steps / n_balls
    return {"n": len(O.bodies) - 6, "perBallStep_us": 1e6 * per_ball, "consolidatedStress": consolidated,
            "contactsPerBall": 2.0 * contacts / (len(O.bodies) - 6)}


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1000,10000,100000")
    ap.add_argument("--updates", type=int, default=20)
    ap.add_argument("--json", default=None, help="also write the figures to this JSON file")
    args = ap.parse_args(argv)
    print(f"msflow {msflow.__version__}: core threads {_core.threads()}, DEM step {DEM_DT:.3g} s", flush=True)
    rows = []
    for n in [int(s) for s in args.sizes.split(",")]:
        r = core_cost(n, args.updates if n < 50000 else max(3, args.updates // 4))
        rows.append(r)
        st = r["stages_us"]
        print(f"  {n:>7} spheres: {r['perSphere_us']:.3f} us per sphere per update (membership {st[0]:.3f}, fit {st[1]:.3f}, "
              f"pressure {st[2]:.3f}, Darcy {st[3]:.3f} in {r['substeps']} sub-steps, forces {st[4]:.3f}); "
              f"{r['meanLinks']:.1f} links per sphere", flush=True)
    costs = [r["perSphere_us"] for r in rows]
    print(f"  per-sphere cost, largest / smallest across sizes: {max(costs) / min(costs):.2f} (linear if <= 1.5)")
    dem = dry_dem_cost()
    print(f"dry YADE DEM step, consolidated {dem['n']}-ball box under triaxial shear: {dem['perBallStep_us']:.3f} us per ball "
          f"(consolidated to {-dem['consolidatedStress']:.0f} Pa, {dem['contactsPerBall']:.2f} contacts per ball)")
    for r in rows:
        print(f"  core / dry DEM per ball at {r['n']} spheres: {r['perSphere_us'] / dem['perBallStep_us']:.2f} (aim <= 0.25)")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"core": rows, "dryDem": dem}, f, indent=1)


if __name__ == "__main__":
    main(sys.argv[1:])
    sys.exit(0)
