"""Cost of the msflow core per sphere per fluid update, against a dry YADE DEM step, in one run.

Run single-threaded on an idle machine:

    OMP_NUM_THREADS=1 yade -n -j1 -x scripts/benchmark_core.py [--sizes 1000,10000,100000] [--updates 20]
    OMP_NUM_THREADS=1 /usr/bin/python3 scripts/benchmark_core.py --fuzz 0.3,0.5 [--sizes 10000] [--rounds 3]
    OMP_NUM_THREADS=1 /usr/bin/python3 scripts/benchmark_core.py --wall-images [--sizes 10000,100000]
    OMP_NUM_THREADS=1 /usr/bin/python3 scripts/benchmark_core.py --layout [--sizes 2000,20000,100000]
    OMP_NUM_THREADS=1 /usr/bin/python3 scripts/benchmark_core.py --darcy-schemes [--fluid-modulus 6.32e6,2.2e9] [--every 1,10,50]
        [--markdown doc/notes/darcy-schemes.md]

Prints, for each size, the median (and the minimum: on a shared machine the least disturbed figure) wall time of one coupled fluid update (membership, strain fit, pressure,
Darcy, forces) per sphere at a sand-like packing (relaxed random packing, solid fraction 0.58, radius 5 mm,
six walls, the paper's fluid parameters, one DEM step per update); then the cost of one dry DEM step per
ball of a consolidated 2,000-ball box under triaxial shear in this same process, and the ratios.
"""
import argparse
import json
import math
import os
import sys
import time

import numpy as np

import msflow
from msflow import _core, provenance
from msflow.paper import PAPER_NORMAL_STIFFNESS

RADIUS, PHI, DENSITY = 0.005, 0.58, 2570.0
KN = PAPER_NORMAL_STIFFNESS
DEM_DT = 0.3 * math.sqrt(DENSITY * 4 / 3 * math.pi * RADIUS**3 / KN)  # a typical stable DEM step for these balls
# (the same as msflow.benchmark_scene's, which needs YADE; this script's core part does not)


def box_planes(side):
    lo, hi = np.zeros(3), np.full(3, side)
    points = np.array([lo, hi, lo, hi, lo, hi])
    normals = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    return points, normals


def core_cost(n, updates, seed=1, fuzz=0.0, wallImages=False, spatialOrder=True, every=1, keepPressures=False, **parameters):
    """One size's cost; *fuzz*: radii uniform in RADIUS (1 +- fuzz), as makeCloud's rRelFuzz; *wallImages* the
    core's parameter; *spatialOrder* whether the core lays the balls out in space (its default) or keeps the
    packing's order, which is random in space as YADE's ids of a makeCloud packing are; *every* the DEM steps
    per update (the strain per update grows with it); *keepPressures* adds the final pressures to the result (the
    same seed gives every variant the same motion, so they compare); *parameters* any other of the core's
    (darcyScheme, fluidModulus)."""
    side = (n * 4 / 3 * math.pi * RADIUS**3 * (1 + fuzz**2) / PHI) ** (1 / 3)
    pos, radii, _ = _core.relaxedPacking(n, np.zeros(3), np.full(3, side), RADIUS, fuzz, seed, 300)
    points, normals = box_planes(side)
    core = msflow.FluidCore(wallImages=wallImages, **parameters)
    core.setSpatialOrder(spatialOrder)
    core.setBalls(pos, radii)
    core.setWalls(planes=(points, normals))
    rng = np.random.default_rng(seed)
    centre = np.full(3, side / 2)
    rate = 1e-6 * every  # compressive strain per update, about the paper's loading
    times, stages, iterations = [], [], []
    for k in range(updates + 1):
        pos = centre + (1 - rate) * (pos - centre) + rng.normal(0, 1e-4 * RADIUS, pos.shape)
        points = centre + (1 - rate) * (points - centre)
        t0 = time.perf_counter()
        core.step(pos, every * DEM_DT, points)
        elapsed = time.perf_counter() - t0
        if k:  # the first update builds the cell grid and measures the network's disorder
            times.append(elapsed)
            d = core.diagnostics()
            stages.append([d["timeMembership"], d["timeStrainFit"], d["timePressure"], d["timeDarcy"], d["timeForces"]])
            iterations.append(d["darcyIterations"])
    d = core.diagnostics()
    share = np.median(np.array(stages), axis=0)
    best = np.min(np.array(stages), axis=0)
    return {"n": n, "perSphere_us": 1e6 * float(np.median(times)) / n, "stages_us": (1e6 * share / n).tolist(),
            "minPerSphere_us": 1e6 * float(np.min(times)) / n, "minStages_us": (1e6 * best / n).tolist(),
            "meanLinks": d["meanLinks"], "substeps": d["substeps"], "rebuilds": d["membershipRebuilds"],
            "iterations": float(np.mean(iterations)), **({"pressures": core.pressures()} if keepPressures else {})}


def costs_in_turns(args, variants):
    """Each size's core cost for every variant (keyword arguments of core_cost), timed in turns --rounds times;
    {size: [the least disturbed (minimum) run of each variant]}."""
    if args.threads:
        _core.setThreads(args.threads)
    best = {}
    for n in [int(s) for s in args.sizes.split(",")]:
        runs = [None] * len(variants)
        for _ in range(args.rounds):
            for k, kw in enumerate(variants):
                r = core_cost(n, args.updates, **kw)
                if runs[k] is None or r["minPerSphere_us"] < runs[k]["minPerSphere_us"]:
                    runs[k] = r
        best[n] = runs
    return best


def graded_costs(args):
    """Equal balls and each grading timed in turns, and the ratios."""
    fuzzes = [0.0] + [float(f) for f in args.fuzz.split(",") if float(f) != 0.0]
    print(f"msflow {msflow.__version__}: core threads {_core.threads()}; gradings {fuzzes} in turns, {args.rounds} rounds",
          flush=True)
    for n, runs in costs_in_turns(args, [{"fuzz": f} for f in fuzzes]).items():
        for f, r in zip(fuzzes, runs):
            mt = r["minStages_us"]
            print(f"  {n:>7} spheres, rRelFuzz {f:g}: {r['minPerSphere_us']:.3f} us per sphere per update (fit {mt[1]:.3f}, "
                  f"membership {mt[0]:.3f}, Darcy {mt[3]:.3f}, forces {mt[4]:.3f}; {r['meanLinks']:.1f} links per sphere), "
                  f"{r['minPerSphere_us'] / runs[0]['minPerSphere_us']:.2f} x equal balls", flush=True)


def wall_image_costs(args):
    """The core with and without wall images timed in turns, and the ratio."""
    print(f"msflow {msflow.__version__}: core threads {_core.threads()}; wall images off and on in turns, "
          f"{args.rounds} rounds", flush=True)
    for n, (off, on) in costs_in_turns(args, [{"wallImages": False}, {"wallImages": True}]).items():
        print(f"  {n:>7} spheres: {off['minPerSphere_us']:.3f} us per sphere per update with the walls' foot points, "
              f"{on['minPerSphere_us']:.3f} with wall images (membership {off['minStages_us'][0]:.3f} -> "
              f"{on['minStages_us'][0]:.3f}, fit {off['minStages_us'][1]:.3f} -> {on['minStages_us'][1]:.3f}, forces "
              f"{off['minStages_us'][4]:.3f} -> {on['minStages_us'][4]:.3f}): {on['minPerSphere_us'] / off['minPerSphere_us']:.2f} x",
              flush=True)


def layout_costs(args):
    """The core with its spatial layout against the caller's order, timed in turns, and the ratio."""
    print(f"msflow {msflow.__version__}: core threads {_core.threads()}; the core's spatial layout against the "
          f"packing's own (random) order in turns, {args.rounds} rounds", flush=True)
    first = None
    for n, (caller, spatial) in costs_in_turns(args, [{"spatialOrder": False}, {"spatialOrder": True}]).items():
        first = first or (caller, spatial)
        print(f"  {n:>7} spheres: {caller['minPerSphere_us'] * 1e3:.0f} ns per sphere per update in the caller's order, "
              f"{spatial['minPerSphere_us'] * 1e3:.0f} laid out in space: {spatial['minPerSphere_us'] / caller['minPerSphere_us']:.2f} x; "
              f"against the smallest size: {caller['minPerSphere_us'] / first[0]['minPerSphere_us']:.2f} x and "
              f"{spatial['minPerSphere_us'] / first[1]['minPerSphere_us']:.2f} x", flush=True)


def darcy_scheme_costs(args):
    """The core with the explicit (sub-stepped) and the implicit Darcy scheme timed in turns at each of
    --fluid-modulus and --every (DEM steps per update), and the ratios; and how far the implicit pressures lie
    from the explicit ones after the same motion. With --markdown, the table under a provenance line."""
    head = (f"msflow {msflow.__version__}: core threads {_core.threads()}; explicit and implicit Darcy in turns, "
            f"{args.rounds} rounds; k {msflow.FluidCore().permeability:g} m/s, DEM step {DEM_DT:.3g} s, "
            f"{args.updates} updates")
    print(head, flush=True)
    columns = ["Ew [Pa]", "spheres", "DEM steps per update", "explicit: us per sphere per update (Darcy)", "explicit sub-steps",
               "implicit: us per sphere per update (Darcy)", "implicit iterations", "implicit / explicit, update (Darcy)",
               "max abs(implicit - explicit) / mean pressure", "explicit spread / mean pressure"]
    rows = []
    for modulus, every in [(float(m), int(e)) for m in args.fluid_modulus.split(",") for e in args.every.split(",")]:
        schemes = [{"darcyScheme": s, "fluidModulus": modulus, "every": every, "keepPressures": True} for s in ("explicit", "implicit")]
        for n, (ex, im) in costs_in_turns(args, schemes).items():
            pe, pi = np.asarray(ex["pressures"]), np.asarray(im["pressures"])
            mean = abs(float(pe.mean()))
            row = [f"{modulus:.3g}", f"{n}", f"{every}", f"{ex['minPerSphere_us']:.3f} ({ex['minStages_us'][3]:.3f})", f"{ex['substeps']}",
                   f"{im['minPerSphere_us']:.3f} ({im['minStages_us'][3]:.3f})", f"{im['iterations']:.0f}",
                   f"{im['minPerSphere_us'] / ex['minPerSphere_us']:.3f} ({im['minStages_us'][3] / ex['minStages_us'][3]:.3f})",
                   f"{float(np.abs(pi - pe).max()) / mean:.2e}", f"{float(pe.max() - pe.min()) / mean:.2e}"]
            rows.append(row)
            print("  " + "; ".join(f"{c}: {v}" for c, v in zip(columns, row)), flush=True)
    if args.markdown:
        repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        lines = ["# Darcy exchange: explicit sub-steps against one implicit step", "",
                 provenance.header(repo, ["OMP_NUM_THREADS=" + os.environ.get("OMP_NUM_THREADS", "(unset)"), "/usr/bin/python3",
                                          "scripts/benchmark_core.py"] + list(sys.argv[1:])).strip(), "", head + ".", "",
                 DARCY_SCHEMES_NOTE, "", "| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
        lines += ["| " + " | ".join(r) + " |" for r in rows]
        with open(args.markdown, "w") as f:
            f.write("\n".join(lines) + "\n")
        print(f"wrote {args.markdown}")


#: What the --darcy-schemes table shows, written once beside the code that measures it.
DARCY_SCHEMES_NOTE = (
    "The benchmark's box (a relaxed random packing, six closed walls) compressed by 1e-6 per DEM step with a "
    "random jitter of 1e-4 radii on every ball at each update, the same motion for both schemes (one seed). "
    "Costs are the least disturbed of the rounds, in microseconds per sphere and update, the Darcy stage in "
    "brackets. The last two columns compare the pressures after the last update. The explicit sub-steps decay "
    "each update's undrained rise as exp(-lambda dt) before the next update, so at long intervals the explicit "
    "field is all but uniform; backward Euler leaves 1 / (1 + lambda dt) of each mode, and under a load spread "
    "over the interval its fixed point is the steady state at any interval, where the sub-steps keep only "
    "(lambda dt) / (exp(lambda dt) - 1) of each mode (test Darcy.SteadyLoadAtLongIntervalsImplicitHoldsTheSteadyState"
    "ExplicitLosesHalf: half of a drained column's steady pressure at an interval of 0.5 H^2 / c). The distance is "
    "therefore the two schemes' difference in the modes faster than the interval, not the error of either.")


def dry_dem_cost(n_balls=2000, steps=400):
    """One dry DEM step per ball: the benchmark box consolidated to 20 kPa, then sheared at 0.01 m/s."""
    from yade import O
    from msflow.benchmark_scene import consolidatedBox, startShear
    from msflow.scene_bodies import contactsPerBall
    triax, n = consolidatedBox(n_balls)
    consolidated, contacts = triax.meanStress, contactsPerBall(n)
    startShear(triax)
    O.run(100, True)
    t0 = time.perf_counter()
    O.run(steps, True)
    per_ball = (time.perf_counter() - t0) / steps / n
    return {"n": n, "perBallStep_us": 1e6 * per_ball, "consolidatedStress": consolidated, "contactsPerBall": contacts}


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1000,10000,100000")
    ap.add_argument("--updates", type=int, default=20)
    ap.add_argument("--json", default=None, help="also write the figures to this JSON file")
    ap.add_argument("--threads", type=int, default=None, help="OpenMP threads of the core (default: OMP_NUM_THREADS)")
    ap.add_argument("--no-dem", action="store_true", help="skip the dry DEM step (the core alone, no YADE needed)")
    ap.add_argument("--fuzz", default=None, metavar="F1,F2,...",
                    help="graded packings (radii r (1 +- F)) against equal balls: each size is timed for 0 and every F "
                         "in turns, --rounds times, and the graded cost is printed over the equal balls'")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--wall-images", action="store_true",
                    help="time the core with wall images against without, in turns (no YADE needed)")
    ap.add_argument("--layout", action="store_true",
                    help="time the core laid out in space (its default) against the packing's own order, in turns "
                         "(no YADE needed)")
    ap.add_argument("--darcy-schemes", action="store_true",
                    help="time the explicit and the implicit Darcy scheme in turns at --fluid-modulus and --every (no "
                         "YADE needed)")
    ap.add_argument("--fluid-modulus", default="%r" % msflow.FluidCore().fluidModulus,
                    help="Ew [Pa] of --darcy-schemes, comma-separated (default the paper's; water 2.2e9)")
    ap.add_argument("--every", default="1,10,50", help="DEM steps per update of --darcy-schemes, comma-separated")
    ap.add_argument("--markdown", default=None, help="with --darcy-schemes, also write the table to this file")
    args = ap.parse_args(argv)
    if args.darcy_schemes:
        darcy_scheme_costs(args)
        return
    if args.layout:
        layout_costs(args)
        return
    if args.fuzz is not None:
        graded_costs(args)
        return
    if args.wall_images:
        wall_image_costs(args)
        return
    if args.threads:
        _core.setThreads(args.threads)
    print(f"msflow {msflow.__version__}: core threads {_core.threads()}, DEM step {DEM_DT:.3g} s", flush=True)
    rows = []
    for n in [int(s) for s in args.sizes.split(",")]:
        r = core_cost(n, args.updates if n < 50000 else max(3, args.updates // 4))
        rows.append(r)
        st = r["stages_us"]
        print(f"  {n:>7} spheres: {r['perSphere_us']:.3f} us per sphere per update (membership {st[0]:.3f}, fit {st[1]:.3f}, "
              f"pressure {st[2]:.3f}, Darcy {st[3]:.3f} in {r['substeps']} sub-steps, forces {st[4]:.3f}); "
              f"{r['meanLinks']:.1f} links per sphere", flush=True)
        mt = r["minStages_us"]
        print(f"           minimum: {r['minPerSphere_us']:.3f} us (membership {mt[0]:.3f}, fit {mt[1]:.3f}, pressure {mt[2]:.3f}, "
              f"Darcy {mt[3]:.3f}, forces {mt[4]:.3f})", flush=True)
    costs = [r["perSphere_us"] for r in rows]
    print(f"  per-sphere cost, largest / smallest across sizes: {max(costs) / min(costs):.2f} (linear if <= 1.5)")
    if args.no_dem:
        if args.json:
            with open(args.json, "w") as f:
                json.dump({"core": rows}, f, indent=1)
        return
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
