"""The linearised fluid-skeleton system of the oedometer column: its leapfrog step, static and flutter modes.

    yade -n -x scripts/coupling_spectrum.py [--multipliers 1,10,100] [--configs consistent:images,...] [--drained left,right]

The column of :mod:`msflow.oedometer_scene` (1,000 balls at 10 kPa, every wall held and closed, no Darcy
flow: the undrained spring, as a sealed scene has it) with Ew set to each multiplier times its constrained
modulus M (the porosity law). For each force model and wall treatment (--configs, model:images or
model:foot) the script builds the fluid's stiffness matrix K_f column by column from the core's own
linearised update (FluidCore.fluidStiffnessProduct), the contacts' K_c from YADE's interactions, and the
eigenvalues of m^-1 (K_c + K_f) (msflow.coupling_spectrum). It prints: the fluid's largest eigenvalue over
the stiffest ball's own spring k_f / m (the estimate the DEM-step check used before it measured); how close
the engine's 30 products of power iteration come to that eigenvalue, and in what time; the critical step
exactly, as the engine now bounds it, and from each ball's own spring, next to O.dt; the real
negative modes (static instability); and the flutter modes' largest need of local damping, pi g / omega,
with how many modes need more than 0.2 and more than 0.7 (YADE's usual damping, and every figure's). With
--drained, those walls are drained (the pressure reflected oddly about theirs, as the engine does; still no
Darcy flow, the limit of a slow drainage): the table then gives each negative mode's growth time in DEM steps
and its share (of sum m |x|^2) on the drained walls' layer, the balls whose spheres cut those walls
(MeasurementSphereFlowEngine.wallLayer), and the flutter modes' that need more than 0.7 of damping, with their
share on the balls without contacts (msflow.coupling_spectrum.unheldModes). --engine sets any other attribute of the engine (--engine
drainedGap=True). The table comes under a provenance line, ready for doc/method.md section 10.
"""
import argparse
import math
import os
import sys
import time

import numpy as np
from yade import O

from msflow import coupling_spectrum as cs, engine_attributes, fluid_stiffness, oedometer_scene as scene, provenance
from msflow.consolidation import insert
from msflow.engine import MeasurementSphereFlowEngine

REPO = os.path.dirname(os.path.dirname(os.path.abspath((lambda: None).__code__.co_filename)))


def arguments(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--multipliers", default="1,10,100", help="Ew over the constrained modulus M")
    p.add_argument("--configs", default="consistent:images,consistent:foot,work:images",
                   help="force model and wall treatment, model:images or model:foot, comma-separated")
    p.add_argument("--damping", type=float, default=0.2, help="NewtonIntegrator damping (the engine reads it)")
    p.add_argument("--nBalls", type=int, default=1000)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--drained", default="", help="walls made drained, comma-separated of " + ",".join(WALLS)
                   + " (default: every wall closed); the table then says where the negative modes sit")
    p.add_argument("--engine", action="append", default=[], metavar="NAME=VALUE",
                   help="another attribute of the engine (--engine drainedGap=True)")
    p.add_argument("--cache", default="results/consolidation", help="folder keeping the built column")
    args = p.parse_args(argv)
    args.engineExtra = engine_attributes.fromOptions(args.engine, p)
    return args


#: The column's walls by the TriaxialStressController's names.
WALLS = ("left", "right", "bottom", "top", "back", "front")


def contacts(bodies):
    """K_c of the scene's real contacts, in the engine's ball order."""
    row = {int(b): k for k, b in enumerate(bodies.ballIds)}
    pairs, normals, kn, ks = [], [], [], []
    for i in O.interactions:
        if i.isReal:
            pairs.append((row.get(i.id1, -1), row.get(i.id2, -1)))
            normals.append(tuple(i.geom.normal))
            kn.append(i.phys.kn)
            ks.append(i.phys.ks)
    return cs.contactMatrix(len(row), pairs, normals, kn, ks)


def case(modulus, multiplier, model, images, damping, drained=(), extra=None):
    O.loadTmp("column")
    tsc = scene.controller()
    tsc.dead = True  # every wall held
    fluid = MeasurementSphereFlowEngine(label="fluid", verbose=False, pressureLaw="porosity",
                                        fluidModulus=multiplier * modulus, permeability=0.0, mode="coupled", every=1,
                                        forceModel=model, wallImages=images,
                                        drainedWalls=[getattr(tsc, f"wall_{name}_id") for name in drained],
                                        **(extra or {}))
    insert(fluid, damping)
    try:
        O.run(1, True)
    except RuntimeError:
        pass  # the DEM-step check refused O.dt: its core has stepped, which is all the spectrum needs
    bodies, core = fluid._bodies, fluid._core
    masses = bodies.masses
    Kf = cs.fluidMatrix(core.fluidStiffnessProduct, len(masses))
    fluidTop = float(np.abs(cs.eigenvalues(Kf, masses)).max())
    clock = time.perf_counter()
    power = fluid_stiffness.largestEigenvalue(core.fluidStiffnessProduct, masses)  # as the engine's check does
    powerTime = time.perf_counter() - clock
    own = float(np.max(fluid._checks.ballStiffness(fluid) / masses))
    Kc = contacts(bodies)
    K = Kc + Kf
    lam = cs.eigenvalues(K, masses)
    need = cs.dampingNeeded(lam)
    finite = need[np.isfinite(need)]
    worst = int(np.argmax(np.where(np.isfinite(need), need, -1)))
    perBall = fluid_stiffness.criticalStep(masses, bodies.contactStiffness(), fluid._checks.ballStiffness(fluid))
    located = None
    if drained:
        layer = np.flatnonzero(np.isin(bodies.ballIds, fluid.wallLayer()))
        loose = np.flatnonzero(np.abs(Kc).reshape(len(masses), 3, -1).sum(axis=(1, 2)) == 0)
        located = (len(layer), len(loose), cs.unheldModes(K, masses, {"layer": layer, "loose": loose}))
    return dict(located=located, ratio=fluidTop / own, power=power / fluidTop, powerTime=powerTime, exact=cs.criticalStep(lam), engine=fluid._checks.stableDt, perBall=perBall,
                negative=cs.negativeModes(lam), need=float(finite.max(initial=0.0)),
                omega=float(abs(np.sqrt(complex(lam[worst])).real)), over02=int(np.sum(need > 0.2)),
                over07=int(np.sum(need > 0.7)), modes=len(lam))


def main(argv):
    args = arguments(argv)
    modulus = scene.measured(args.cache, args.nBalls, args.seed)
    print(provenance.header(REPO, ["yade", "-n", "-x", "scripts/coupling_spectrum.py"] + list(argv)), flush=True)
    drained = [name for name in args.drained.split(",") if name]
    unknown = sorted(set(drained) - set(WALLS))
    if unknown:
        raise SystemExit(f"--drained: {unknown} are not walls of the column ({', '.join(WALLS)})")
    walls = (f"the {' and '.join(drained)} wall{'s' if len(drained) > 1 else ''} drained, the others closed" if drained
             else "closed")
    walls += "".join(f", {name} = {value!r}" for name, value in args.engineExtra.items())
    print(f"column: {args.nBalls} balls, every wall held, {walls}, no Darcy flow, O.dt {O.dt:.3g} s, NewtonIntegrator "
          f"damping {args.damping:g}; constrained modulus M {modulus:.3g} Pa (dry step of 1 kPa)", flush=True)
    where = (" | negative modes' growth time 1 / sqrt(-lambda) [DEM steps] (most negative first) | their share on the "
             "drained walls' layer (balls in it) | flutter needing > 0.7: mean share on the layer / on balls without "
             "contacts (balls without contacts)") if drained else ""
    print("| Ew / M | force model, walls | fluid's largest eigenvalue / stiffest ball's own k_f / m | the engine's "
          "power iteration / that eigenvalue (its time) | critical step "
          "[us]: exact / engine / from each ball's own spring (O.dt) | real negative modes | flutter: largest "
          "damping needed (omega [1/s]) | modes needing > 0.2 / > 0.7 (of all)" + where + " | wall time |")
    print("|---" * (9 + 3 * bool(drained)) + "|")
    for multiplier in (float(m) for m in args.multipliers.split(",")):
        for config in args.configs.split(","):
            model, walls = config.split(":")
            clock = time.time()
            r = case(modulus, multiplier, model, walls == "images", args.damping, drained, args.engineExtra)
            located = ""
            if r["located"] is not None:
                count, loose, modes = r["located"]
                negative = [m for m in modes if math.isinf(m["need"])]
                flutter = [m for m in modes if not math.isinf(m["need"])]
                located = (" | " + (", ".join(f"{1 / math.sqrt(-m['lam'].real) / O.dt:.0f}" for m in negative) or "-")
                           + " | " + (", ".join(f"{m['shares']['layer']:.2f}" for m in negative) or "-") + f" ({count})"
                           + " | " + (f"{np.mean([m['shares']['layer'] for m in flutter]):.2f} / "
                                      f"{np.mean([m['shares']['loose'] for m in flutter]):.2f}" if flutter else "-")
                           + f" ({loose})")
            print(f"| {multiplier:g} | {model}, {'wall images' if walls == 'images' else 'foot points'} | {r['ratio']:.1f} | "
                  f"{r['power']:.3f} ({1e3 * r['powerTime']:.0f} ms) | "
                  f"{1e6 * r['exact']:.1f} / {1e6 * r['engine']:.1f} / {1e6 * r['perBall']:.1f} ({1e6 * O.dt:.1f}) | "
                  f"{r['negative']} | {r['need']:.3g} ({r['omega']:.3g}) | {r['over02']} / {r['over07']} ({r['modes']})"
                  f"{located} | {time.time() - clock:.0f} s |", flush=True)


main(sys.argv[1:])
