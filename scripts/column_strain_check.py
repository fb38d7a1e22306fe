"""Do the spheres' strains read the consolidation column's compression? A dry load step on the column of
msflow.oedometer_scene, followed by a core that never acts on the balls (issue 12's early fall, issue 15).

    yade -n -x scripts/column_strain_check.py [--damping 0.2] [--cache results/consolidation]

A 1 kPa step on the top wall (the oedometer: lateral walls and bottom held). Every 5 DEM steps a FluidCore (no
Darcy, forces never applied) follows the motion. Every 2,500 steps the script prints the column's strain from
its walls, the spheres' volume-weighted mean strain, and for each fifth of the column (by the balls' heights
at the step, from the bottom): the spheres' incremental strain, the same read in one shot from the start, and
a single affine fit of that fifth's ball displacements (compression positive). In Terzaghi's consolidation
the fluid's storage is -M_f d(eps_v): if the spheres read a share alpha of the skeleton's compression, the
pressure decays with c_v = k / (rho_w g (1/M_f + alpha/M)), faster than Terzaghi's for alpha < 1.
"""
import argparse
import os
import sys

import numpy as np
from yade import O

import msflow
from msflow import oedometer_scene as scene, provenance
from msflow.scene_bodies import SceneBodies


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--damping", type=float, default=0.2, help="NewtonIntegrator damping after the step")
    p.add_argument("--cache", default="results/consolidation", help="folder keeping the built column")
    args = p.parse_args(argv)
    repo = os.path.dirname(os.path.dirname(os.path.abspath((lambda: None).__code__.co_filename)))
    print(provenance.header(repo, ["yade", "-n", "-x", "scripts/column_strain_check.py"] + list(argv)), flush=True)
    scene.measured(args.cache)
    O.loadTmp("column")
    tsc = scene.controller()
    scene.newton().damping = args.damping
    bodies = SceneBodies(warn=None)
    start, walls0 = bodies.gather()
    core = msflow.FluidCore(darcy=False)
    core.setBalls(start, bodies.radii)
    core.setWalls(planes=(walls0, bodies.planeNormals))
    core.step(start, 0.0, walls0)
    h0, weights = scene.height(tsc), bodies.radii ** 3
    fifth = np.minimum(((start[:, 1] - O.bodies[tsc.wall_bottom_id].state.pos[1]) / h0 * 5).astype(int), 4)
    scene.loadStep(tsc, 1e3)
    for block in range(8):
        for _ in range(500):
            O.run(5, True)
            balls, walls = bodies.gather()
            core.step(balls, 5 * O.dt, walls)
        shot = msflow.FluidCore(darcy=False)
        shot.setBalls(start, bodies.radii)
        shot.setWalls(planes=(walls0, bodies.planeNormals))
        shot.step(balls, 0.0, walls)
        incremental, oneShot = -core.volumetricStrains(), -shot.volumetricStrains()
        column = (h0 - scene.height(tsc)) / h0
        parts = []
        for k in range(5):
            sel = fifth == k
            x = start[sel] - start[sel].mean(axis=0)
            u = (balls[sel] - start[sel]) - (balls[sel] - start[sel]).mean(axis=0)
            affine = np.trace(np.linalg.lstsq(x, u, rcond=None)[0])
            parts.append(f"{np.average(incremental[sel], weights=weights[sel]):.2e} / "
                         f"{np.average(oneShot[sel], weights=weights[sel]):.2e} / {-affine:.2e}")
        mean = np.average(incremental, weights=weights)
        print(f"after {2500 * (block + 1):>5} steps: column {column:.3g}, spheres {mean:.3g} ({mean / column:.2f} x); "
              f"fifths from the bottom, spheres incremental / one shot / affine fit of the balls: "
              + "; ".join(parts), flush=True)


main(sys.argv[1:])
sys.exit(0)
