"""The engine under yade.mpy on a benchmark box: the split update against the serial one, and what the split costs.

    /usr/bin/python3 scripts/benchmark_mpi.py --scene BOX [--check 3,5] [--time 2,3] [--steps 100] [--rounds 2]
                     [--every 1] [--out results/mpi] [--doc doc/mpi.md] [--quick] [--report-from results.json]

BOX is a saved box (a benchmark box of scripts/benchmark_engine.py, or a specimen); every run is one
``scripts/mpi_box.py`` (its walls held still, settling under gravity, the engine coupled, one core thread).

1. **Same answer**: 20 steps in one process, then one more step in one process and, in turn, split over each of
   ``--check`` processes (the master and 2, 4 workers by default): the largest difference of that step's pressures,
   ball and wall pore forces, relative to the largest value, and whether each worker holds its own balls' forces.
2. **Cost**: ``--steps`` steps in one process and split over each of ``--time`` processes, each coupled and dry
   (no engine) in turns for ``--rounds`` rounds (the best of each is kept): seconds per step after the split, the
   engine's cost (coupled less dry) and its own timers on the master (the gather of positions, the fluid update,
   the setting of forces). More processes than this machine has cores (2) time the sharing of the cores, not the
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


def cost(scene, work, processes, steps, rounds, every):
    """Per process count, the best of *rounds* of the coupled and the dry run (timed in turns)."""
    print("cost:", flush=True)
    best, dry = {}, {}
    for r in range(rounds):
        for nproc in [1] + list(processes):
            where = ["--serial"] if nproc == 1 else ["--np", nproc]
            rec = run(scene, os.path.join(work, f"cost-np{nproc}-round{r}.json"), "--steps", steps, "--every", every, *where)
            perStep = rec["seconds"] / (steps - 1)
            if nproc not in best or perStep < best[nproc]["perStep"]:
                best[nproc] = dict(perStep=perStep, processes=nproc, balls=len(rec["ids"]), updates=rec["timers"]["updates"],
                                   **perUpdate(rec))
            rec = run(scene, os.path.join(work, f"dry-np{nproc}-round{r}.json"), "--steps", steps, "--dry", *where)
            dry[nproc] = min(dry.get(nproc, float("inf")), rec["seconds"] / (steps - 1))
    for nproc, row in best.items():
        row["dryPerStep"] = dry[nproc]
    return [best[k] for k in sorted(best)]


def report(results):
    lines = ["# The engine under yade.mpy", "", results["header"], "",
             "The master (rank 0) runs the fluid update on every ball; the workers run the DEM of their subdomains and "
             "send their balls' positions for each update, and receive their balls' pore forces "
             "(msflow.mpi_link; doc/user-guide.md, *More than one process*). Scene: `scripts/mpi_box.py` on "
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
    lines += ["", "## Cost", "",
              f"{results['steps']} steps, best of {results['rounds']} rounds, each coupled run in turn with the dry run "
              "(no engine) of the same processes; time per step after the split; the engine's cost per ball-step "
              "(coupled less dry); and the engine's own timers on the master per ball and update (ns): the gather of "
              "positions, the fluid update, the setting of forces. On the master a timer also holds the time it waits "
              "for the workers' DEM to reach the engine.", "",
              "| processes (workers) | s per step | dry s per step | coupled / dry | engine, ns per ball-step | gather | "
              "fluid update | forces |",
              "|---|---|---|---|---|---|---|---|"]
    for r in results["cost"]:
        label = "1 (serial)" if r["processes"] == 1 else f"{r['processes']} ({r['processes'] - 1})"
        shared = ", more processes than cores" if r["processes"] > results["cores"] else ""
        engine = 1e9 * (r["perStep"] - r["dryPerStep"]) / r["balls"]
        lines.append(f"| {label}{shared} | {r['perStep']:.4f} | {r['dryPerStep']:.4f} | {r['perStep'] / r['dryPerStep']:.2f} | "
                     f"{engine:.0f} | {r['gather']:.0f} | {r['core']:.0f} | {r['scatter']:.0f} |")
    lines += ["", *reading(results["cost"], results["cores"])]
    return "\n".join(lines) + "\n"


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
        out.append(f"* {r['processes'] - 1} worker(s){note}: mpy's own DEM takes {r['dryPerStep'] / serial['dryPerStep']:.2f} x "
                   f"the serial DEM's time, and the engine {engine:.2f} x its serial cost per step.")
    return out


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", required=True)
    ap.add_argument("--check", default="3,5", help="process counts of the same-answer check")
    ap.add_argument("--time", default="2,3", help="process counts timed against the serial run")
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--every", type=int, default=1)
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
        args.check, args.time, args.steps, args.rounds = "3", "3", 10, 1
    if args.steps < 2:
        ap.error("--steps: at least 2 (the first is the split's)")
    os.makedirs(args.out, exist_ok=True)
    from msflow import provenance
    results = dict(header=provenance.header(REPO, ["/usr/bin/python3", "scripts/benchmark_mpi.py"] + argv), scene=args.scene, steps=args.steps, rounds=args.rounds, every=args.every, cores=os.cpu_count() or 1,
                   check=check(args.scene, args.out, [int(x) for x in args.check.split(",")]),
                   cost=cost(args.scene, args.out, [int(x) for x in args.time.split(",")], args.steps, args.rounds, args.every))
    json.dump(results, open(os.path.join(args.out, "results.json"), "w"), indent=1)
    for r in results["check"]:
        print(f"np {r['processes']}: pressures {r['pressures']:.1e}, ball forces {r['ballForces']:.1e}, wall forces "
              f"{r['wallForces']:.1e}, held {r['held']}")
    for r in results["cost"]:
        print(f"np {r['processes']}: {r['perStep']:.4f} s per step (dry {r['dryPerStep']:.4f}); ns per ball-update: gather "
              f"{r['gather']:.0f}, fluid {r['core']:.0f}, forces {r['scatter']:.0f}")
    if not args.quick:
        with open(args.doc, "w") as f:
            f.write(report(results))
        print(f"wrote {args.doc}")


if __name__ == "__main__":
    main(sys.argv[1:])
