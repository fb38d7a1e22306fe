"""Cost of MeasurementSphereFlowEngine in a YADE run, against the same run without it, in one process.

    OMP_NUM_THREADS=1 yade -n -j1 -x scripts/benchmark_engine.py [--balls 2000] [--fuzz 0] [--steps 1000] [--threads 0]
                     [--repeats 5] [--warmup 200] [--chunk 25] [--consolidate-steps 400000] [--start cloud|relaxed|grown] [--seed 1] [--friction 0.6]
                     [--runs every1,auto]
                     [--scene results/benchmark-box-2000.yade.gz] [--memory] [--json FILE]

A box of balls (msflow.benchmark_scene: the paper's balls, or with --fuzz graded ones, radii uniform in
5 mm x (1 +- fuzz); 20 kPa, friction 0.6) is sheared at 0.01 m/s
with its lateral walls at 20 kPa. It is consolidated until its criterion is met or for 400,000 steps (no
wall-time bound; the 2,000-ball box takes all the steps, about 15 minutes here), so it is the same box
on every machine, and kept in --scene for the next
run; --consolidate-steps N stops earlier, leaving an agitated box (as users' boxes often are when they
start shearing). The same stretch of the run is timed without and with the fluid, for `coupled` at every = 1 (with
and without `overlap`), 5 and 20, `undrained`, `auto` and YADE's FlowEngine (undrained, as in scripts/compare_flowengine.py): the two runs go in turns of --chunk steps in two YADE
scenes (O.addScene), and each pair is run --repeats times. A control row runs the dry scene against
itself. For each run the script prints the ratio of
the summed wall times (fluid / dry), the range of the pairs' ratios, and the share of the fluid's time spent gathering
positions, in the fluid model (the core, or the lumped cell; with overlap, the time YADE waited for the
core) and in setting forces. Running the two in turns of a few tens of milliseconds keeps the ratio honest
on a machine whose speed drifts (--chunk 1000 times whole runs one after the other, for comparison).
Shorter turns follow the drift better, but each switch of scene costs some time, added to both runs,
which pulls every ratio towards 1. The control row shows the noise that is left.
"""
import argparse
import json
import math
import os
import sys
import time

from yade import O
from yade.wrapper import NewtonIntegrator, Sphere

from msflow import MeasurementSphereFlowEngine, _core, provenance
from msflow.benchmark_names import boxName
from msflow.benchmark_scene import consolidatedBox, startShear
from msflow.core import CORE_STAGES
from msflow.scene_bodies import contactsPerBall


def prepared(scene, engine_kw, warmup):
    """The saved box in YADE scene *scene*, with the fluid engine if *engine_kw* is not None, sheared for
    *warmup* steps (--warmup; the first fluid update scans the scene and measures the network)."""
    O.switchToScene(scene)
    O.loadTmp("msflow-benchmark")
    triax = [e for e in O.engines if e.label == "triax"][0]
    fluid = None
    if engine_kw is not None and engine_kw.get("kind") == "flowengine":
        fluid = attachFlowEngine(triax)
    elif engine_kw is not None:
        fluid = MeasurementSphereFlowEngine(label="fluid", verbose=False, **engine_kw)
        engines = list(O.engines)
        engines.insert([k for k, e in enumerate(engines) if isinstance(e, NewtonIntegrator)][0], fluid)
        O.engines = engines
    startShear(triax)
    O.run(warmup, True)
    if isinstance(fluid, MeasurementSphereFlowEngine):
        fluid.resetTimers()  # the timers and their count of updates start here
        fluid.__dict__["_stagesAtReset"] = stageTotals(fluid)
    return fluid


def attachFlowEngine(triax):
    """YADE's FlowEngine on the box, undrained as in scripts/compare_flowengine.py (six no-flux walls, its
    'default' preset, K_f = Ew n so that its law matches msflow's), inserted where that script puts it."""
    from msflow.comparison_methods import attach_fluid
    balls = sum(4 / 3 * math.pi * b.shape.radius**3 for b in O.bodies if isinstance(b.shape, Sphere))
    n0 = 1 - balls / (triax.width * triax.height * triax.depth)
    return attach_fluid({"kind": "flowengine"}, list(range(6)), 0.0, n0)  # benchmark_scene's walls: ids 0-5, thickness 0




def stageTotals(fluid):
    """The core's wall time so far in each stage of its update [s] (0 in the lumped model, which has no core step)."""
    d = fluid.diagnostics() if fluid._core is not None else {}
    return {k: d.get("totalTime" + k, 0.0) for k in CORE_STAGES}


def residentBytes():
    """This process's resident memory [bytes] (Linux /proc)."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return 1024 * int(line.split()[1])
    return 0


def enginePerBall(n, dryScene, wetScene, warmup):
    """The engine's memory per ball [bytes]: resident memory with the box sheared --warmup steps with the coupled
    engine, minus the same box sheared without it (the same scene slot, loaded the same way)."""
    prepared(wetScene, None, warmup)
    before = residentBytes()
    prepared(wetScene, dict(mode="coupled", every=1), warmup)
    return (residentBytes() - before) / n


def yadeStages(dryScene, steps, n, warmup):
    """Where the dry run's time goes, by YADE engine [ns per ball-step], over *steps* steps with YADE's engine
    timing on (O.timingEnabled), run after the timed pairs: whether YADE's own collider or contact loop is the
    floor at this size."""
    from yade import timing
    prepared(dryScene, None, warmup)
    O.timingEnabled = True
    timing.reset()
    O.run(steps, True)
    stages = {(e.label or type(e).__name__): e.execTime / steps / n for e in O.engines}
    O.timingEnabled = False
    return stages


def timed_pair(steps, engine_kw, dryScene, wetScene, chunk, warmup):
    """Wall times of the same *steps* without and with the fluid, run in turns of *chunk* steps in two
    scenes, so that both see the same drifts of the machine's speed, and first in every other turn."""
    prepared(dryScene, None, warmup)
    fluid = prepared(wetScene, engine_kw, warmup)
    spent = {dryScene: 0.0, wetScene: 0.0}
    for turn, start in enumerate(range(0, steps, chunk)):
        k = min(chunk, steps - start)
        for scene in ((dryScene, wetScene) if turn % 2 == 0 else (wetScene, dryScene)):  # neither always goes first
            O.switchToScene(scene)
            t0 = time.perf_counter()
            for _ in range(k):  # O.step, not O.run: an O.run call waits far longer than a step
                O.step()
            spent[scene] += time.perf_counter() - t0
    return spent[dryScene], spent[wetScene], fluid


#: The runs to time: name -> (label, the fluid engine's attributes). The control runs the dry scene against
#: itself: what the method of measuring alone makes of no change.
RUNS = {"control": ("control: dry against dry", None), "every1": ("coupled, every 1", dict(mode="coupled", every=1)),
        "every1-nooverlap": ("coupled, every 1, no overlap", dict(mode="coupled", every=1, overlap=False)),
        "every5": ("coupled, every 5", dict(mode="coupled", every=5)),
        "every20": ("coupled, every 20", dict(mode="coupled", every=20)),
        "undrained": ("undrained", dict(mode="undrained")), "auto": ("auto", dict()),
        "flowengine": ("FlowEngine (DEM-PFV)", dict(kind="flowengine"))}


def parser():
    """The command line of this script."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--balls", type=int, default=2000)
    ap.add_argument("--fuzz", type=float, default=0.0, help="graded balls: radii uniform in r (1 +- fuzz), makeCloud's rRelFuzz")
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--threads", type=int, default=0, help="the engine's threads attribute (0: its choice)")
    ap.add_argument("--repeats", type=int, default=5, help="dry / fluid pairs timed per run (at least 1)")
    ap.add_argument("--warmup", type=int, default=200, help="steps sheared before each timed run (at least 1)")
    ap.add_argument("--chunk", type=int, default=25, help="steps run in one scene before switching to the other")
    ap.add_argument("--scene", default=None, help="the consolidated box: read if it exists, else built and saved "
                    "(default results/benchmark-box-<balls>.yade.gz)")
    ap.add_argument("--consolidate-steps", dest="consolidate", type=int, default=400000,
                    help="most DEM steps of the consolidation (fewer: an agitated box)")
    ap.add_argument("--start", default="cloud", choices=("cloud", "relaxed", "grown"),
                    help="how the box starts: a cloud compacted by the walls, a relaxed random packing, or a cloud whose "
                         "radii grow with friction (msflow.benchmark_scene)")
    ap.add_argument("--seed", type=int, default=1, help="the packing's random seed")
    ap.add_argument("--friction", type=float, default=0.6, help="the contacts' friction coefficient in the shear "
                    "(and, for a grown box, in its growth)")
    ap.add_argument("--runs", default=None, help="the runs to time, of: control, every1, every1-nooverlap, every5, "
                    "every20, undrained, auto, flowengine (default all)")
    ap.add_argument("--memory", action="store_true", help="also measure the coupled engine's resident memory per ball")
    ap.add_argument("--json", default=None)
    return ap


def scenePath(args):
    """Where the box of *args* is kept: --scene, else a name under results/ that tells the boxes apart."""
    return args.scene or os.path.join("results", boxName(args.balls, args.fuzz, args.consolidate, args.start, args.seed,
                                                          args.friction))


def box(scene, args):
    """The consolidated box in O, read from *scene* or built as *args* say and saved there: (triax, balls)."""
    if os.path.exists(scene):
        O.load(scene)
        triax = [e for e in O.engines if e.label == "triax"][0]
        n = sum(1 for b in O.bodies if isinstance(b.shape, Sphere))
        print(f"box read from {scene}", flush=True)
    else:
        triax, n = consolidatedBox(args.balls, seed=args.seed, maxSeconds=math.inf, maxSteps=args.consolidate,
                                   rRelFuzz=args.fuzz, start=args.start, friction=args.friction,
                                   progress=lambda line: print(line, flush=True))
        os.makedirs(os.path.dirname(scene) or ".", exist_ok=True)
        O.save(scene)
    return triax, n


def chosenRuns(ap, runs):
    """The names of :data:`RUNS` in --runs *runs* (all if None); an unknown one ends the script."""
    chosen = runs.split(",") if runs else list(RUNS)
    unknown = set(chosen) - set(RUNS)
    if unknown:
        ap.error(f"--runs: unknown {sorted(unknown)}; choose from {', '.join(RUNS)}")
    return chosen


def addCounts(fluid, timers, stages, rebuilt):
    """Add *fluid*'s timers, core stage times since :func:`prepared` and membership counts to the sums."""
    for k, v in fluid.timers().items():
        timers[k] += v
    now = stageTotals(fluid)
    for k in CORE_STAGES:
        stages[k] += now[k] - fluid.__dict__["_stagesAtReset"][k]
    if fluid.chosenMode in ("coupled", "undrained"):
        d = fluid.diagnostics()
        for k in rebuilt:  # counted since the engine was made: the warm-up steps of prepared() included
            rebuilt[k] += d.get(k, 0)


def timedRun(kw, args, dryScene, wetScene):
    """One run, its engine attributes *kw* (None: the control), timed in --repeats pairs: ({the pairs' dry and
    fluid wall times, the fluid's timers, stage times and membership counts summed over the pairs}, the last
    pair's engine)."""
    rebuilt = dict.fromkeys(("membershipRebuilds", "membershipLocalRebuilds", "updates"), 0)
    dries, walls, timers = [], [], dict.fromkeys(("gather", "core", "scatter", "updates"), 0.0)
    stages = dict.fromkeys(CORE_STAGES, 0.0)
    for _ in range(args.repeats):
        wet_kw = None if kw is None or "kind" in kw else dict(kw, threads=args.threads)
        dry, wall, fluid = timed_pair(args.steps, kw if wet_kw is None else wet_kw, dryScene, wetScene, args.chunk,
                                      args.warmup)
        dries.append(dry)
        walls.append(wall)
        if isinstance(fluid, MeasurementSphereFlowEngine):
            addCounts(fluid, timers, stages, rebuilt)
    return dict(dries=dries, walls=walls, timers=timers, stages=stages, rebuilt=rebuilt), fluid


def ratioRow(label, t):
    """The run's fluid / dry wall-time ratio, over all pairs and per pair, from :func:`timedRun`'s sums *t*: the
    control's whole row, the first entries of a fluid run's."""
    return {"run": label, "ratio": sum(t["walls"]) / sum(t["dries"]),
            "pairRatios": [wall / dry for dry, wall in zip(t["dries"], t["walls"])]}


def fluidRow(label, t, fluid, n):
    """A fluid run's row from :func:`timedRun`'s sums *t* and last engine *fluid*, on a box of *n* balls."""
    timers, stages, rebuilt = t["timers"], t["stages"], t["rebuilt"]
    updates = timers["updates"]
    spent = timers["gather"] + timers["core"] + timers["scatter"]
    return {**ratioRow(label, t),
            "mode": fluid.chosenMode, "every": fluid.chosenEvery,
            "shares": {k: timers[k] / spent for k in ("gather", "core", "scatter")} if spent > 0 else {},
            "fluidPerUpdate_us": 1e6 * spent / max(updates, 1), "coreThreads": fluid._core.stepThreads(),
            "overlapped": fluid.diagnostics()["overlappedUpdates"] / max(fluid.updates, 1),
            "perBallPerUpdate_us": {k: 1e6 * timers[k] / max(updates, 1) / n for k in ("gather", "core", "scatter")},
            "stagesPerBallPerUpdate_ns": {k: 1e9 * stages[k] / max(updates, 1) / n for k in CORE_STAGES},
            "rebuildsPer100": 100.0 * rebuilt["membershipRebuilds"] / max(rebuilt["updates"], 1),
            "localRebuildsPer100": 100.0 * rebuilt["membershipLocalRebuilds"] / max(rebuilt["updates"], 1)}


def rowLines(row):
    """The printed lines of a :func:`ratioRow` (the control) or :func:`fluidRow`."""
    label, ratios = row["run"], row["pairRatios"]
    if "mode" not in row:  # the control, which has no fluid to describe
        return [f"  {label:>28}: {row['ratio']:.3f} x (pairs {min(ratios):.3f}-{max(ratios):.3f})"]
    sh, pb = row["shares"], row["perBallPerUpdate_us"]
    lines = [f"  {label:>28}: {row['ratio']:.3f} x dry (pairs {min(ratios):.3f}-{max(ratios):.3f}; "
             f"mode {row['mode']}, every {row['every']}); fluid update {row['fluidPerUpdate_us']:.0f} us: gather "
             f"{sh.get('gather', 0):.0%}, model {sh.get('core', 0):.0%}, scatter {sh.get('scatter', 0):.0%}; core on "
             f"{row['coreThreads']} thread(s), {row['overlapped']:.0%} of updates overlapped",
             f"  {'':>28}  per ball per update: gather {pb['gather']:.3f} us, model {pb['core']:.3f} us "
             f"(YADE's wait, when overlapped), scatter {pb['scatter']:.3f} us; candidate lists rebuilt at "
             f"{row['rebuildsPer100']:.0f} and searched around fast balls at {row['localRebuildsPer100']:.0f} of 100 "
             "updates"]
    if any(row["stagesPerBallPerUpdate_ns"].values()):
        lines.append(f"  {'':>28}  core stages, ns per ball per update: " + ", ".join(
            f"{k} {v:.0f}" for k, v in row["stagesPerBallPerUpdate_ns"].items()))
    return lines


def main(argv):
    """Time the chosen runs on the box, a row each (printed, and with --json written with the dry timings)."""
    ap = parser()
    args = ap.parse_args(argv)
    if min(args.repeats, args.steps, args.chunk, args.warmup) < 1:
        ap.error("--repeats, --steps, --chunk and --warmup must be at least 1")
    repo = os.path.dirname(os.path.dirname(os.path.abspath((lambda: None).__code__.co_filename)))
    print(provenance.header(repo, ["OMP_NUM_THREADS=" + os.environ.get("OMP_NUM_THREADS", "(unset)"), "yade", "-n",
                                   "-j1", "-x", "scripts/benchmark_engine.py"] + list(argv)), flush=True)
    triax, n = box(scenePath(args), args)
    print(f"box of {n} balls at {-triax.meanStress:.0f} Pa after {O.iter} steps, {contactsPerBall(n):.2f} contacts "
          f"per ball; YADE threads {_core.threads()}", flush=True)
    O.saveTmp("msflow-benchmark")
    dryScene, wetScene = O.thisScene, O.addScene()
    rows, dryAll = [], []
    for label, kw in (RUNS[k] for k in chosenRuns(ap, args.runs)):
        t, fluid = timedRun(kw, args, dryScene, wetScene)
        dryAll += [1e6 * dry / args.steps / n for dry in t["dries"]]
        rows.append(fluidRow(label, t, fluid, n) if isinstance(fluid, MeasurementSphereFlowEngine) else ratioRow(label, t))
        for line in rowLines(rows[-1]):
            print(line, flush=True)
    print(f"  dry: {min(dryAll):.3f}-{max(dryAll):.3f} us per ball-step over {len(dryAll)} runs (the machine's drift)",
          flush=True)
    yade = yadeStages(dryScene, args.steps, n, args.warmup)
    print("  dry run by YADE engine, ns per ball-step: " + ", ".join(f"{k} {v:.0f}" for k, v in yade.items()), flush=True)
    memory = enginePerBall(n, dryScene, wetScene, args.warmup) if args.memory else None
    if memory is not None:
        print(f"  the coupled engine's resident memory: {memory:.0f} bytes per ball", flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"balls": n, "dryPerBallStep_us": dryAll, "runs": rows, "engineBytesPerBall": memory,
                       "contactsPerBall": contactsPerBall(n), "yadeThreads": _core.threads(),
                       "dryByEngine_ns": yade}, f, indent=1)


if __name__ == "__main__":
    main(sys.argv[1:])
    sys.exit(0)
