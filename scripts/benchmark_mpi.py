"""The engine under yade.mpy on a benchmark box: the split update against the serial one, and what the split costs.

    /usr/bin/python3 scripts/benchmark_mpi.py --scene BOX [--check 3,5] [--time 2,3] [--steps 100] [--rounds 2]
                     [--every 1] [--out results/mpi] [--doc doc/mpi.md] [--quick] [--report-from results.json]

BOX is a saved box (a benchmark box of scripts/benchmark_engine.py, or a specimen); every run is one
``scripts/mpi_box.py`` (its walls held still, settling under gravity, the engine coupled, one core thread).

1. **Same answer**: 20 steps in one process, then one more step in one process and, in turn, split over each of
   ``--check`` processes (the master and 2, 4 workers by default): the largest difference of that step's pressures,
   ball and wall pore forces, relative to the largest value, and whether each worker holds its own balls' forces.
   Then the workers' update (``mpiFluid='check'``, ``--workers-steps`` split steps) against the master's from the
   same positions.
2. **Cost**: ``--steps`` steps in one process and split over each of ``--time`` processes (the fluid by the master
   and by the workers), each coupled and dry (no engine) in turns for ``--rounds`` rounds (the best of each is
   kept): seconds per step after the split, the engine's cost (coupled less dry) and its own timers on the master
   (the gather of positions, the fluid update, the setting of forces), and the halo's size and traffic. More processes than this machine has cores (2) time the sharing of the cores, not the
   method, and are marked so.

Writes OUT/results.json and the report ``--doc`` (``--report-from`` writes it again from a results.json, under
the header of the run that measured it: nothing is measured again).
"""
import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
BOX = os.path.join(HERE, "mpi_box.py")


def run(scene, out, *args, timeout=1800):
    """One mpi_box.py run; its record (or an error naming the run)."""
    cmd = ["yade", "-n", "-x", BOX, scene, out, "--threads", "1"] + [str(a) for a in args]
    t0 = time.time()
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout,
                          env=dict(os.environ, OMP_NUM_THREADS="1"))
    if proc.returncode != 0 or not os.path.exists(out):
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stdout[-3000:]}")
    record = json.load(open(out))
    print(f"  {' '.join(str(a) for a in args)}: {time.time() - t0:.0f} s", flush=True)
    return record


def difference(serial, split):
    """Largest relative differences of the split update from the serial one."""
    out = {}
    for name in ("pressures", "ballForces", "wallForces"):
        a, b = np.array(serial[name]), np.array(split[name])
        out[name] = float(np.abs(b - a).max() / np.abs(a).max())
    held = np.array([split["held"][str(i)] for i in split["ids"]])
    out["held"] = bool(np.array_equal(held, np.array(split["ballForces"])))
    out["balls"] = len(split["ids"])
    return out


def perUpdate(record):
    """The engine's timers on the master in ns per ball and update."""
    t = record["timers"]
    n, u = len(record["ids"]), max(t["updates"], 1)
    return {k: 1e9 * t[k] / (u * n) for k in ("gather", "core", "scatter")}  # ns per ball per update


def check(scene, work, processes):
    print("same answer:", flush=True)
    serial = run(scene, os.path.join(work, "check-serial.json"), "--serial", "--prerun", 20, "--steps", 1)
    rows = []
    for nproc in processes:
        split = run(scene, os.path.join(work, f"check-np{nproc}.json"), "--np", nproc, "--prerun", 20, "--steps", 1)
        rows.append(dict(difference(serial, split), processes=nproc))
    return rows


def checkWorkers(scene, work, processes, steps):
    """mpiFluid='check': the workers' update against the master's from the same positions, over *steps* steps."""
    print("the workers' update:", flush=True)
    rows = []
    for nproc in processes:
        rec = run(scene, os.path.join(work, f"workers-check-np{nproc}.json"), "--np", nproc, "--prerun", 20, "--steps",
                  steps, "--mpi-fluid", "check")
        rows.append(dict(rec["mpiCheck"], processes=nproc, balls=len(rec["ids"]), halo=rec["halo"], updates=rec["updates"]))
    return rows


def cost(scene, work, processes, steps, rounds, every):
    """Per process count, the best of *rounds* of the coupled and the dry run (timed in turns)."""
    print("cost:", flush=True)
    best, dry = {}, {}
    runs = [(1, "master")] + [(n, fluid) for n in processes for fluid in ("master", "workers")]
    for r in range(rounds):
        for nproc, fluid in runs:
            where = ["--serial"] if nproc == 1 else ["--np", nproc, "--mpi-fluid", fluid]
            rec = run(scene, os.path.join(work, f"cost-np{nproc}-{fluid}-round{r}.json"), "--steps", steps, "--every", every,
                      *where)
            perStep = rec["seconds"] / (steps - 1)
            if (nproc, fluid) not in best or perStep < best[nproc, fluid]["perStep"]:
                best[nproc, fluid] = dict(perStep=perStep, processes=nproc, fluid=fluid, balls=len(rec["ids"]),
                                          updates=rec["timers"]["updates"], halo=rec["halo"], margin=rec["haloMargin"],
                                          meanRadius=rec["meanRadius"], workers=rec["workers"], **perUpdate(rec))
            if fluid == "master":  # (the dry run has no fluid to place)
                rec = run(scene, os.path.join(work, f"dry-np{nproc}-round{r}.json"), "--steps", steps, "--dry", *where[:2])
                dry[nproc] = min(dry.get(nproc, float("inf")), rec["seconds"] / (steps - 1))
    for (nproc, _), row in best.items():
        row["dryPerStep"] = dry[nproc]
    return [best[k] for k in runs]


def report(results):
    lines = ["# The engine under yade.mpy", "", results["header"], "",
             "With mpiFluid='master' (the default) the master (rank 0) runs the fluid update on every ball; the "
             "workers run the DEM of their subdomains and send their balls' positions for each update, and receive "
             "their balls' pore forces (msflow.mpi_link). With mpiFluid='workers' each worker updates its own balls' "
             "spheres on a halo of its neighbours' after the master's first update (msflow.mpi_update, "
             "msflow.mpi_fluid; doc/user-guide.md, *More than one process*). Scene: `scripts/mpi_box.py` on "
             f"`{os.path.basename(results['scene'])}`, walls held still, settling under gravity, coupled every "
             f"{results['every']}, one core thread.", "",
             "## Same answer", "",
             "20 steps in one process, then one step in one process and, in turn, split (the master and its workers): "
             "the largest difference in that step's update, relative to the largest value.", "",
             "| processes (workers) | balls | pressures | ball forces | wall forces | workers hold their balls' forces |",
             "|---|---|---|---|---|---|"]
    for r in results["check"]:
        lines.append(f"| {r['processes']} ({r['processes'] - 1}) | {r['balls']:,} | {r['pressures']:.1e} | "
                     f"{r['ballForces']:.1e} | {r['wallForces']:.1e} | {'yes' if r['held'] else '**no**'} |")
    lines += ["", "### The workers' update", "",
              "mpiFluid='check' (msflow.mpi_update): 20 steps in one process, then "
              f"{results['workersSteps']} split, the first update by the master (on every ball), the others by the "
              "workers (each its own balls' spheres on its halo), the master updating every ball beside them from the "
              "same positions: the largest difference over those updates, relative to the largest value (a wall's "
              "force: over the largest pressure times its area).", "",
              "| processes (workers) | pressures | strains | ball forces | wall forces / (p_max x area) | "
              "own balls per worker | halo balls per worker |", "|---|---|---|---|---|---|---|"]
    for r in results["workersCheck"]:
        lines.append(f"| {r['processes']} ({r['processes'] - 1}) | {r['pressures']:.1e} | {r['strains']:.1e} | "
                     f"{r['ballForces']:.1e} | {r['wallPressures']:.1e} | "
                     f"{', '.join(f'{h[0]:,}' for h in r['halo'])} | {', '.join(f'{h[1]:,}' for h in r['halo'])} |")
    lines += ["", "## Cost", "",
              f"{results['steps']} steps, best of {results['rounds']} rounds, each coupled run in turn with the dry run "
              "(no engine) of the same processes; time per step after the split; the engine's cost per ball-step "
              "(coupled less dry); and the engine's own timers on the master per ball and update (ns): the gather of "
              "positions, the fluid update, the setting of forces. On the master a timer also holds the time it waits "
              "for the workers' DEM to reach the engine. With the workers' update (mpiFluid='workers') the first "
              "timer holds the whole of it as the master waits for it (the workers' DEM and fluid), the second the "
              "master's taking of the workers' state and its checks; the dry run is mpy's own, with its own halo.", "",
              "| processes (workers) | fluid by | s per step | dry s per step | coupled / dry | engine, ns per ball-step | "
              "gather (wait) | fluid update (state) | forces |",
              "|---|---|---|---|---|---|---|---|---|"]
    for r in results["cost"]:
        label = "1 (serial)" if r["processes"] == 1 else f"{r['processes']} ({r['processes'] - 1})"
        shared = ", more processes than cores" if r["processes"] > results["cores"] else ""
        engine = 1e9 * (r["perStep"] - r["dryPerStep"]) / r["balls"]
        lines.append(f"| {label}{shared} | {'-' if r['processes'] == 1 else r['fluid']} | {r['perStep']:.4f} | "
                     f"{r['dryPerStep']:.4f} | {r['perStep'] / r['dryPerStep']:.2f} | {engine:.0f} | {r['gather']:.0f} | "
                     f"{r['core']:.0f} | {r['scatter']:.0f} |")
    lines += ["", *reading(results["cost"], results["cores"]), "", *halo(results)]
    return "\n".join(lines) + "\n"


def halo(results):
    """What the halo costs, from the runs' counters, and what that predicts for 64 workers of 50,000 balls."""
    rows = [r for r in results["cost"] if r["processes"] > 1 and r["fluid"] == "workers" and r["halo"] and r.get("workers")]
    if not rows:
        return []
    out = ["## The halo", "",
           "Per worker, from its counters in the workers' runs above: its own balls, the halo it holds (mpy's mirrors, "
           "widened by the engine to rho_max + r_max + 2 verletDist), the bytes its refreshes of the halo send per "
           "update, those over the halo's size (8 bytes per value and refresh: the refreshes per update; slabs in x "
           "send as many balls as they mirror), the seconds per update of its core's update and of its core's builds "
           "(the first, and again where mpy's detections changed the halo's balls).", "",
           "| processes (workers) | own balls | halo balls | bytes sent per update | refreshes per update | core update, ms | "
           "builds, s (count) |", "|---|---|---|---|---|---|---|"]
    perBall = []
    for r in rows:
        for (own, held, sent), work in zip(r["halo"], r["workers"]):
            refreshes = sent / (8.0 * held) if held else float("nan")
            if held:
                perBall.append(refreshes)
            step = 1e3 * work["stepSeconds"] / max(r["updates"] - 2, 1)  # (the first two updates are the master's)
            out.append(f"| {r['processes']} ({r['processes'] - 1}) | {own:,} | {held:,} | {sent:,.0f} | "
                       f"{f'{refreshes:.1f}' if held else '- (no neighbour)'} | {step:.1f} | "
                       f"{work['buildSeconds']:.2f} ({work['builds']}) |")
    if not perBall:
        return out
    refreshes = float(np.median(perBall))
    # A cube of 50,000 balls (solid fraction 0.6) in a cubic decomposition: its own balls within the halo's width of
    # its faces go to its neighbours at each refresh.
    diameter = 2 * rows[0]["meanRadius"]
    width = rows[0]["margin"] / diameter  # [diameters]
    side = (50000 * np.pi / 6 / 0.6) ** (1.0 / 3.0)  # [diameters]
    shell = 1.0 - max(side - 2 * width, 0.0) ** 3 / side ** 3
    out += ["", f"Prediction for 64 workers of 50,000 balls each (a 4 x 4 x 4 decomposition of cubes at solid fraction "
            f"0.6, {side:.0f} diameters a side): the engine widened the halo to {width:.2f} ball diameters, so "
            f"{shell:.0%} of a cube's balls lie within it of a face, and each refresh sends about "
            f"{8 * shell * 50000 / 1e3:,.0f} kB to its neighbours: {refreshes:.1f} refreshes per update, "
            f"{8 * shell * 50000 * refreshes / 1e6:.2f} MB per worker and update, independent of the number of workers "
            "(weak scaling); the sums over the cell add a few values per wall per update (allgather)."]
    return out


def reading(rows, cores):
    """What the cost table says, computed from it."""
    serial = rows[0]
    out = ["What it says:", "",
           f"* The serial engine's fluid update runs beside YADE's step (the `overlap`, its timer shows only the "
           f"collection); the split engine's cannot (the workers wait in the engine's own place in the step), so "
           f"its whole update shows on the master."]
    for r in rows[1:]:
        engine = (r["perStep"] - r["dryPerStep"]) / (serial["perStep"] - serial["dryPerStep"])
        note = " (more processes than cores: shared, not divided)" if r["processes"] > cores else ""
        out.append(f"* {r['processes'] - 1} worker(s), the fluid by the {r['fluid']}{note}: mpy's own DEM takes "
                   f"{r['dryPerStep'] / serial['dryPerStep']:.2f} x the serial DEM's time, the engine "
                   f"{engine:.2f} x its serial cost per step, and the coupled step {r['perStep'] / serial['perStep']:.2f} x "
                   "the serial coupled step.")
    byKey = {(r["processes"], r["fluid"]): r for r in rows}
    for n in sorted({r["processes"] for r in rows if r["processes"] > 1}):
        master, workers = byKey.get((n, "master")), byKey.get((n, "workers"))
        if master is None or workers is None or not workers.get("workers"):
            continue
        extra = 1e3 * (workers["perStep"] - master["perStep"])
        core = 1e3 * max(w["stepSeconds"] for w in workers["workers"]) / max(workers["updates"] - 2, 1)
        masterCore = 1e-6 * master["core"] * master["balls"]
        out.append(f"* {n - 1} worker(s): the workers' update costs {extra:+.1f} ms per step against the master's. Its "
                   f"slowest worker's core takes {core:.1f} ms per update where the master's took {masterCore:.1f} ms on "
                   "every ball; the rest is what the workers' update adds: the halo's refreshes, the state each worker "
                   "sends the master per update (pressure, strain, vapour and reference position: 48 bytes per ball), "
                   "and the wider halo in mpy's own exchange of states at every step.")
    return out


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", required=True)
    ap.add_argument("--check", default="3,5", help="process counts of the same-answer check")
    ap.add_argument("--time", default="2,3", help="process counts timed against the serial run")
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--every", type=int, default=1)
    ap.add_argument("--workers-steps", type=int, default=30, help="split steps of the workers' update check")
    ap.add_argument("--out", default="results/mpi")
    ap.add_argument("--doc", default=os.path.join(REPO, "doc", "mpi.md"))
    ap.add_argument("--quick", action="store_true", help="3 processes, 10 steps, 1 round, no report")
    ap.add_argument("--report-from", default=None, help="write the report from a results.json of an earlier run")
    args = ap.parse_args(argv)
    if args.report_from:
        results = json.load(open(args.report_from))
        with open(args.doc, "w") as f:
            f.write(report(results))
        print(f"wrote {args.doc}")
        return
    if not os.path.exists(args.scene):
        ap.error(f"--scene: no file {args.scene} (make one with scripts/benchmark_engine.py, or save a specimen)")
    if args.quick:
        args.check, args.time, args.steps, args.rounds, args.workers_steps = "3", "3", 10, 1, 5
    if args.steps < 2:
        ap.error("--steps: at least 2 (the first is the split's)")
    os.makedirs(args.out, exist_ok=True)
    from msflow import provenance
    results = dict(header=provenance.header(REPO, ["/usr/bin/python3", "scripts/benchmark_mpi.py"] + argv), scene=args.scene, steps=args.steps, rounds=args.rounds, every=args.every, cores=os.cpu_count() or 1,
                   check=check(args.scene, args.out, [int(x) for x in args.check.split(",")]),
                   workersSteps=args.workers_steps,
                   workersCheck=checkWorkers(args.scene, args.out, [int(x) for x in args.check.split(",")],
                                             args.workers_steps),
                   cost=cost(args.scene, args.out, [int(x) for x in args.time.split(",")], args.steps, args.rounds, args.every))
    json.dump(results, open(os.path.join(args.out, "results.json"), "w"), indent=1)
    for r in results["check"]:
        print(f"np {r['processes']}: pressures {r['pressures']:.1e}, ball forces {r['ballForces']:.1e}, wall forces "
              f"{r['wallForces']:.1e}, held {r['held']}")
    for r in results["workersCheck"]:
        print(f"np {r['processes']}, the workers' update: pressures {r['pressures']:.1e}, ball forces "
              f"{r['ballForces']:.1e}, walls {r['wallPressures']:.1e}; halo {r['halo']}")
    for r in results["cost"]:
        print(f"np {r['processes']} ({r['fluid']}): {r['perStep']:.4f} s per step (dry {r['dryPerStep']:.4f}); ns per "
              f"ball-update: gather {r['gather']:.0f}, fluid {r['core']:.0f}, forces {r['scatter']:.0f}")
    if not args.quick:
        with open(args.doc, "w") as f:
            f.write(report(results))
        print(f"wrote {args.doc}")


if __name__ == "__main__":
    main(sys.argv[1:])
