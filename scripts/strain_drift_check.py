"""Do the spheres' strains add up to the box's? A dry load step on the paper's loose box, followed by a core
that never acts on the balls.

    yade -n -x scripts/strain_drift_check.py

The total stress on the six walls is raised by 2 kPa. Every 5 DEM steps, a FluidCore (no Darcy, forces
never applied) follows the motion. Every 5,000 steps the script prints four strains, compression positive:
the box strain from the walls; the mean of the spheres' cumulative incremental strains; a single global
affine fit of all ball displacements since the load step; and one-shot sphere fits from the start
configuration.
"""
import os
import sys

import numpy as np
from yade import O

import msflow
from msflow import provenance, specimen
from msflow.scene_bodies import SceneBodies

REPO = os.path.dirname(os.path.dirname(os.path.abspath((lambda: None).__code__.co_filename)))
print(provenance.header(REPO, ["yade", "-n", "-x", "scripts/strain_drift_check.py"] + sys.argv[1:]), flush=True)
spec = specimen.prepare("box", "loose", seed=1)
cell, tsc = spec.cell, spec.cell.controller()
bodies = SceneBodies(warn=None)
start, walls0 = bodies.gather()
planes = bodies.planeNormals
incremental = msflow.FluidCore(darcy=False)
incremental.setBalls(start, bodies.radii)
incremental.setWalls(planes=(walls0, planes))
incremental.step(start, 0.0, walls0)
v0 = cell.volume()
tsc.goal1 = tsc.goal2 = tsc.goal3 = tsc.goal1 - 2000.0
for block in range(6):
    for _ in range(1000):
        O.run(5, True)
        balls, walls = bodies.gather()
        incremental.step(balls, 5 * O.dt, walls)
    x = start - start.mean(axis=0)
    u = (balls - start) - (balls - start).mean(axis=0)
    affine = np.linalg.lstsq(x, u, rcond=None)[0].T
    oneShot = msflow.FluidCore(darcy=False)
    oneShot.setBalls(start, bodies.radii)
    oneShot.setWalls(planes=(walls0, planes))
    oneShot.step(balls, 0.0, walls)
    print(f"after {5000 * (block + 1):>5} steps: box {(v0 - cell.volume()) / v0:.3g}, spheres (incremental) "
          f"{-incremental.volumetricStrains().mean():.3g}, global affine fit of the balls {-np.trace(affine):.3g}, "
          f"spheres (one shot from the start) {-oneShot.volumetricStrains().mean():.3g}", flush=True)
sys.exit(0)
