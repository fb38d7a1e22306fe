"""The engine's cost per ball against the number of balls: scripts/benchmark_engine.py at each size, one table.

    /usr/bin/python3 scripts/benchmark_scale.py [--sizes 2000,20000,100000] [--yade-threads 1,2] [--steps 1000]
                     [--repeats 3] [--warmup 200] [--consolidate-steps 10000] [--runs every1,every5,every20,undrained,auto,flowengine]
                     [--flowengine-upto 100000] [--start relaxed|grown] [--seed 1] [--friction 0.6] [--fuzz 0]
                     [--json results/benchmark_scale.json] [--doc doc/scaling.md] [--boxes results] [--quick]

Each size runs in its own ``yade -n -x scripts/benchmark_engine.py`` process (its own memory, so the resident
memory per ball is the engine's at that size), once per YADE thread count (``yade -jN`` with
``OMP_NUM_THREADS=N``). The boxes start as relaxed random packings (msflow.benchmark_scene) consolidated to
20 kPa for a fixed number of DEM steps, not by wall time, so they are the same on every machine and still
agitated when the shear starts, as users' boxes often are; each is built once and cached under results/
(the script says how long each took). ``--start grown`` prepares them another way, as many users do: a
makeCloud whose radii TriaxialStressController grows with friction (``--friction``, ``--seed``). Every run is
timed in turns against the dry run of the same state in the same process (see benchmark_engine.py), YADE's
FlowEngine (undrained, its default preset) too on boxes up to --flowengine-upto balls. Written: the JSON of
every size, doc/scaling.md (tables: ratio to dry, ns per ball-step, the core's stages, rebuilds, memory) and
doc/figures/scaling.png (log-log ns per
ball-step against N). ``--quick``: two small boxes, a few steps (a smoke test).
"""
import argparse
import json
import os
import subprocess
import sys
import time

from msflow.benchmark_names import boxName
from msflow.core import CORE_STAGES

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
RUNS = "every1,every5,every20,undrained,auto,flowengine"


def box_path(n, args):
    """Where the box of *n* balls is kept: benchmark_engine.py's name for it under --boxes."""
    return os.path.join(args.boxes, boxName(n, args.fuzz, args.consolidate, args.start, args.seed, args.friction))


def runsAt(n, args):
    """--runs at *n* balls: without FlowEngine above --flowengine-upto."""
    runs = args.runs.split(",")
    return ",".join(r for r in runs if r != "flowengine" or n <= args.flowengine_upto)


def run_size(n, threads, args, out):
    """benchmark_engine.py at *n* balls on *threads* YADE threads; its JSON, with the box's build time."""
    scene = box_path(n, args)
    built = not os.path.exists(scene)
    cmd = ["yade", "-n", f"-j{threads}", "-x", os.path.join(HERE, "benchmark_engine.py"), "--balls", str(n),
           "--start", args.start, "--seed", str(args.seed), "--friction", str(args.friction),
           "--fuzz", str(args.fuzz),
           "--consolidate-steps", str(args.consolidate), "--scene", scene,
           "--steps", str(args.steps), "--repeats", str(args.repeats), "--warmup", str(args.warmup), "--runs", runsAt(n, args), "--memory", "--json", out]
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    print(f"benchmark_scale: {n} balls, YADE -j{threads}" + (" (building the box first)" if built else ""), flush=True)
    t0 = time.time()
    seen = []
    with subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True) as done:
        for line in done.stdout:  # passed on as it comes: the box's progress, then each run's row
            seen.append(line)
            if line.startswith("  ") or line.startswith("box "):
                print("   " + line.rstrip(), flush=True)
    if done.returncode != 0:
        raise RuntimeError(f"benchmark_scale: {n} balls failed (rc {done.returncode}):\n{''.join(seen)[-3000:]}")
    with open(out) as f:
        result = json.load(f)
    result.update(threads=threads, wall_s=time.time() - t0, boxBuilt=built)
    return result


def dry_ns(result):
    """The dry run's ns per ball-step: the median over its timed runs (the machine drifts)."""
    values = sorted(result["dryPerBallStep_us"])
    return 1e3 * values[len(values) // 2]


def findRun(result, name):
    """The run called *name* in one size's *result*, or None where it was not run (FlowEngine past its sizes)."""
    return next((x for x in result["runs"] if x["run"] == name), None)


def runNames(rows):
    """Every run's name over *rows*, in the order first met."""
    names = []
    for r in rows:
        names += [x["run"] for x in r["runs"] if x["run"] not in names]
    return names


def coreNs(run):
    """The core's ns per ball per update of *run*: the sum of its stages."""
    return sum(run.get("stagesPerBallPerUpdate_ns", {}).values())


def table(results, threads):
    rows = [r for r in results if r["threads"] == threads]
    names = runNames(rows)
    lines = [f"### YADE on {threads} thread(s)", "",
             "| run | " + " | ".join(f"{r['balls']:,} balls" for r in rows) + " |",
             "|---|" + "---|" * len(rows),
             "| dry, ns per ball-step | " + " | ".join(f"{dry_ns(r):.0f}" for r in rows) + " |",
             "| dry, by YADE engine (timing on) | " + " | ".join(
                 ", ".join(f"{k} {v:.0f}" for k, v in r.get("dryByEngine_ns", {}).items() if v >= 1) or "-" for r in rows)
             + " |"]
    for name in names:
        cells = []
        for r in rows:
            run = findRun(r, name)
            cells.append("not run" if run is None else f"{run['ratio']:.2f}x"
                         + (f" ({run['mode']}, every {run['every']})" if "mode" in run else ""))
        lines.append(f"| {name}: ratio to dry | " + " | ".join(cells) + " |")
    for name in names:
        cells = []
        for r in rows:
            run = findRun(r, name)
            if run is None or "mode" not in run:
                cells.append("-")
                continue
            st, pb = run["stagesPerBallPerUpdate_ns"], run["perBallPerUpdate_us"]
            cells.append(" / ".join(f"{st.get(k, 0):.0f}" for k in CORE_STAGES)
                         + f" (sum {coreNs(run):.0f}); gather {1e3 * pb.get('gather', 0):.0f}, scatter "
                           f"{1e3 * pb.get('scatter', 0):.0f}; rebuilt {run.get('rebuildsPer100', 0):.0f}, local "
                           f"{run.get('localRebuildsPer100', 0):.0f}")
        if any(c != "-" for c in cells):
            lines.append(f"| {name}: ns per ball per update | " + " | ".join(cells) + " |")
    lines.append("| engine memory, bytes per ball | "
                 + " | ".join(f"{r['engineBytesPerBall']:.0f}" for r in rows) + " |")
    lines.append("| contacts per ball | " + " | ".join(f"{r['contactsPerBall']:.2f}" for r in rows) + " |")
    return lines + [""]


def figure(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len({r["threads"] for r in results}), figsize=(11, 4.5), squeeze=False)
    for ax, threads in zip(axes[0], sorted({r["threads"] for r in results})):
        rows = sorted((r for r in results if r["threads"] == threads), key=lambda r: r["balls"])
        sizes = [r["balls"] for r in rows]
        ax.loglog(sizes, [dry_ns(r) for r in rows], "k-o", label="dry")
        for name in runNames(rows):
            have = [(r["balls"], dry_ns(r) * findRun(r, name)["ratio"]) for r in rows if findRun(r, name)]
            ax.loglog(*zip(*have), "--s" if "FlowEngine" in name else "-o", label=name)
        ax.set_xlabel("balls")
        ax.set_ylabel("ns per ball-step")
        ax.set_title(f"YADE -j{threads}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    os.makedirs(os.path.dirname(path), exist_ok=True)
    fig.savefig(path, dpi=110)


def kernelNs(sizes, out):
    """scripts/benchmark_core.py's kernel figure at each size [ns per ball per update] (its JSON written to *out*),
    on one thread: the core
    alone on a relaxed packing, no YADE (the floor the YADE runs' core stages are held to)."""
    cmd = ["/usr/bin/python3", os.path.join(HERE, "benchmark_core.py"), "--no-dem", "--sizes", ",".join(map(str, sizes)),
           "--json", out]
    subprocess.run(cmd, env=dict(os.environ, OMP_NUM_THREADS="1"), check=True, stdout=subprocess.DEVNULL)
    with open(out) as f:
        return {str(c["n"]): 1e3 * c["perSphere_us"] for c in json.load(f)["core"]}


def verdict(ok):
    return "met" if ok else "**missed**"


def targets(results, kernel):
    """The issue's targets, each with the measured figure and whether it is met, on YADE -j1."""
    rows = sorted((r for r in results if r["threads"] == 1), key=lambda r: r["balls"])
    if not rows:
        return []
    lines = ["### Targets (YADE on 1 thread)", "", "| target | measured | |", "|---|---|---|"]
    big = [r for r in rows if r["balls"] >= 20000]
    for name, bound, sizes in (("coupled, every 1", 2.0, big), ("coupled, every 20", 1.15, big), ("auto", 1.1, rows)):
        got = [(r["balls"], findRun(r, name)) for r in sizes if findRun(r, name)]
        if got:
            lines.append(f"| {name}: at most {bound}x dry | " + ", ".join(f"{run['ratio']:.2f}x at {n:,}" for n, run in got)
                         + f" | {verdict(all(run['ratio'] <= bound for _, run in got))} |")
    modes = {f"{findRun(r, 'auto')['mode']}, every {findRun(r, 'auto')['every']}" for r in rows if findRun(r, "auto")}
    lines.append(f"| auto picks the same model at every size | {'; '.join(sorted(modes))} | {verdict(len(modes) == 1)} |")
    core = [(r["balls"], coreNs(findRun(r, "coupled, every 1"))) for r in rows if findRun(r, "coupled, every 1")]
    if len(core) > 1:
        (n0, c0), (n1, c1) = core[0], core[-1]
        lines.append(f"| core at {n1:,} within 1.3x of {n0:,} (coupled, every 1) | {c1:.0f} / {c0:.0f} ns = "
                     f"{c1 / c0:.2f}x | {verdict(c1 <= 1.3 * c0)} |")
        k = kernel.get(str(n1))
        if k:
            lines.append(f"| core at {n1:,} within 1.5x of benchmark_core.py's kernel | {c1:.0f} / {k:.0f} ns = "
                         f"{c1 / k:.2f}x | {verdict(c1 <= 1.5 * k)} |")
    mem = max(r["engineBytesPerBall"] for r in rows)
    lines.append(f"| engine memory at most 2 kB per ball | at most {mem:.0f} bytes | {verdict(mem <= 2048)} |")
    return lines + [""]


def write_doc(results, args, command, path, figure_path, header, kernel):
    made = (f"relaxed random packings (seed {args.seed}) consolidated to 20 kPa by the walls"
            if args.start == "relaxed" else
            f"makeCloud clouds (seed {args.seed}) whose radii TriaxialStressController grew to 20 kPa with friction "
            f"{args.friction:g} (internalCompaction)")
    balls = ("the paper's balls (radius 5 mm" if not args.fuzz else
             f"graded balls (radii uniform in 5 mm x (1 +- {args.fuzz:g}), makeCloud's rRelFuzz") + \
        f", kn 5.0x10^6.5 N/m, friction {args.friction:g})"
    lines = ["# Cost per ball against the number of balls", "", header,
             f"Boxes of {balls}, {made} "
             f"for at most {args.consolidate} DEM steps (or until within 1% of the stress with an unbalanced force "
             "below 0.01), sheared at 0.01 m/s with the lateral walls at "
             f"20 kPa; each run sheared {args.warmup} steps, then timed for {args.steps} steps x {args.repeats} pairs in "
             "turns against the dry run "
             "(scripts/benchmark_engine.py). Ratios are fluid / dry wall time of the same steps. The core's stages "
             "are Membership (displacements, candidate lists, members) / StrainFit / Pressure / Darcy / Forces; "
             "gather and scatter are the engine's Python side; rebuilt and local are full and fast-ball rebuilds "
             "of the candidate lists per 100 updates. Memory: resident memory of the box after the warm-up with "
             "the coupled engine (every 1) minus without it, per ball.", ""]
    lines += targets(results, kernel)
    for threads in sorted({r["threads"] for r in results}):
        lines += table(results, threads)
    if kernel:
        lines += ["The core alone (scripts/benchmark_core.py --no-dem, one thread, a relaxed packing, one DEM step "
                  "per update), ns per ball per update: " + ", ".join(f"{int(n):,} balls {v:.0f}" for n, v in kernel.items())
                  + ".", ""]
    lines += [f"![ns per ball-step against N]({os.path.relpath(figure_path, os.path.dirname(path))})", "",
              "Wall time of each size (box build included where it was built): "
              + ", ".join(f"{r['balls']:,} balls on -j{r['threads']} {r['wall_s']:.0f} s"
                          + (" (box built)" if r["boxBuilt"] else "") for r in results) + ".", ""]
    with open(path, "w") as f:
        f.write("\n".join(lines))


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="2000,20000,100000")
    ap.add_argument("--yade-threads", default="1,2")
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--warmup", type=int, default=200, help="steps sheared before each timed run")
    ap.add_argument("--consolidate-steps", dest="consolidate", type=int, default=10000)
    ap.add_argument("--start", default="relaxed", choices=("relaxed", "grown"),
                    help="the boxes: relaxed random packings loaded by the walls, or clouds grown by the controller "
                         "with friction (msflow.benchmark_scene)")
    ap.add_argument("--seed", type=int, default=1, help="the packings' random seed")
    ap.add_argument("--fuzz", type=float, default=0.0, help="graded balls: radii uniform in 5 mm x (1 +- fuzz), "
                    "makeCloud's rRelFuzz")
    ap.add_argument("--friction", type=float, default=0.6, help="the contacts' friction (for grown boxes in the "
                    "growth too)")
    ap.add_argument("--runs", default=RUNS)
    ap.add_argument("--flowengine-upto", type=int, default=100000, metavar="N",
                    help="time FlowEngine only on boxes of at most N balls")
    ap.add_argument("--json", default=os.path.join(REPO, "results", "benchmark_scale.json"))
    ap.add_argument("--doc", default=os.path.join(REPO, "doc", "scaling.md"))
    ap.add_argument("--figure", default=os.path.join(REPO, "doc", "figures", "scaling.png"))
    ap.add_argument("--boxes", default=os.path.join(REPO, "results"), help="where the consolidated boxes are kept")
    ap.add_argument("--report-from", default=None, metavar="JSON",
                    help="write the document and figure from an earlier run's JSON (an interrupted run's too)")
    ap.add_argument("--quick", action="store_true",
                    help="sizes 300,600, YADE on 1 thread, 40 steps, 1 pair, consolidated 200 steps")
    args = ap.parse_args(argv)
    if args.quick:
        args.sizes, args.yade_threads, args.steps, args.repeats, args.consolidate = "300,600", "1", 40, 1, 200
        args.warmup = 50
    try:
        sizes = [int(x) for x in args.sizes.split(",")]
        threads = [int(x) for x in args.yade_threads.split(",")]
    except ValueError:
        ap.error("--sizes and --yade-threads: comma-separated integers")
    if min(sizes) < 2 or min(threads) < 1 or min(args.steps, args.repeats, args.consolidate, args.warmup) < 1:
        ap.error("sizes >= 2, threads, steps, repeats, warm-up and consolidation steps >= 1")
    command = ["/usr/bin/python3", "scripts/benchmark_scale.py"] + argv
    if args.report_from:
        with open(args.report_from) as f:
            saved = json.load(f)
        results, command = saved["results"], saved["command"]
        args.steps, args.repeats, args.consolidate = saved["steps"], saved["repeats"], saved["consolidate"]
        args.warmup = saved.get("warmup", 200)
        args.start, args.seed = saved.get("start", "relaxed"), saved.get("seed", 1)
        args.friction, args.fuzz = saved.get("friction", 0.6), saved.get("fuzz", 0.0)
        figure(results, args.figure)
        write_doc(results, args, command, args.doc, args.figure, saved["header"] + saved.get("remark", ""),
                  saved.get("kernel", {}))
        print(f"benchmark_scale: wrote {args.doc} and {args.figure} from {args.report_from}", flush=True)
        return
    from msflow import provenance
    header = provenance.header(REPO, command)  # the commit the runs ran on, kept for --report-from
    os.makedirs(os.path.dirname(args.json), exist_ok=True)
    results = []
    for t in threads:
        for n in sizes:
            results.append(run_size(n, t, args, args.json + f".{n}.j{t}"))
            with open(args.json, "w") as f:  # what is measured so far survives an interrupted run
                json.dump({"header": header, "command": command, "steps": args.steps, "repeats": args.repeats,
                           "consolidate": args.consolidate, "warmup": args.warmup, "start": args.start, "seed": args.seed,
                           "friction": args.friction, "fuzz": args.fuzz, "results": results}, f, indent=1)
    kernel = kernelNs(sizes, args.json + ".kernel")
    with open(args.json, "w") as f:
        json.dump({"header": header, "command": command, "steps": args.steps, "repeats": args.repeats,
                   "consolidate": args.consolidate, "warmup": args.warmup, "start": args.start, "seed": args.seed,
                   "friction": args.friction, "fuzz": args.fuzz, "results": results, "kernel": kernel}, f, indent=1)
    figure(results, args.figure)
    write_doc(results, args, command, args.doc, args.figure, header, kernel)
    print(f"benchmark_scale: wrote {args.json}, {args.doc} and {args.figure}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
