"""Cost of MeasurementSphereFlowEngine in a YADE run, against the same run without it, in one process.

    OMP_NUM_THREADS=1 yade -n -j1 -x scripts/benchmark_engine.py [--balls 2000] [--steps 1000] [--threads 0]

A box of balls (msflow.benchmark_scene: the paper's balls, 20 kPa, friction 0.6) is sheared at 0.01 m/s
with its lateral walls at 20 kPa. The same stretch of the run is timed without the fluid, and with it
for `coupled` at every = 1, 5 and 20, and for `auto`. For each run the script prints the wall-time
ratio to the dry run and the share of the fluid's time spent gathering positions, in the fluid model
(the core, or the lumped cell) and in setting forces. YADE runs on one thread; the fluid core on the
engine's `threads` (--threads; 0, the default, lets the engine choose) while YADE waits for it.
"""
import argparse
import json
import sys
import time

from yade import O
from yade.wrapper import NewtonIntegrator

from msflow import MeasurementSphereFlowEngine, _core
from msflow.benchmark_scene import consolidatedBox, contactsPerBall, startShear


def timed_run(steps, engine_kw):
    O.loadTmp("msflow-benchmark")
    triax = [e for e in O.engines if e.label == "triax"][0]
    fluid = None
    if engine_kw is not None:
        fluid = MeasurementSphereFlowEngine(label="fluid", verbose=False, **engine_kw)
        engines = list(O.engines)
        engines.insert([k for k, e in enumerate(engines) if isinstance(e, NewtonIntegrator)][0], fluid)
        O.engines = engines
    startShear(triax)
    O.run(200, True)  # the first fluid update scans the scene and measures the network
    if fluid is not None:
        fluid.resetTimers()  # the timers and their count of updates start here
    t0 = time.perf_counter()
    O.run(steps, True)
    return time.perf_counter() - t0, fluid


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--balls", type=int, default=2000)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--threads", type=int, default=0, help="the engine's threads attribute (0: its choice)")
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    triax, n = consolidatedBox(args.balls)
    print(f"box of {n} balls at {-triax.meanStress:.0f} Pa, {contactsPerBall(n):.2f} contacts per ball; "
          f"YADE threads {_core.threads()}", flush=True)
    O.saveTmp("msflow-benchmark")
    dry, _ = timed_run(args.steps, None)
    print(f"  dry: {1e6 * dry / args.steps / n:.3f} us per ball-step", flush=True)
    rows = []
    for label, kw in [("coupled, every 1", dict(mode="coupled", every=1)), ("coupled, every 5", dict(mode="coupled", every=5)),
                      ("coupled, every 20", dict(mode="coupled", every=20)), ("auto", dict())]:
        wall, fluid = timed_run(args.steps, dict(kw, threads=args.threads))
        t = fluid.timers()
        updates = t["updates"]
        spent = t["gather"] + t["core"] + t["scatter"]
        row = {"run": label, "ratio": wall / dry, "mode": fluid.chosenMode, "every": fluid.chosenEvery,
               "shares": {k: t[k] / spent for k in ("gather", "core", "scatter")} if spent > 0 else {},
               "fluidPerUpdate_us": 1e6 * spent / max(updates, 1), "coreThreads": fluid._core.stepThreads(),
               "perBallPerUpdate_us": {k: 1e6 * t[k] / max(updates, 1) / n for k in ("gather", "core", "scatter")}}
        rows.append(row)
        sh = row["shares"]
        print(f"  {label:>18}: {row['ratio']:.3f} x dry (mode {row['mode']}, every {row['every']}); fluid update "
              f"{row['fluidPerUpdate_us']:.0f} us: gather {sh.get('gather', 0):.0%}, model {sh.get('core', 0):.0%}, "
              f"scatter {sh.get('scatter', 0):.0%}; core on {row['coreThreads']} thread(s)", flush=True)
        pb = row["perBallPerUpdate_us"]
        print(f"  {'':>18}  per ball per update: gather {pb['gather']:.3f} us, model {pb['core']:.3f} us, "
              f"scatter {pb['scatter']:.3f} us", flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"balls": n, "dryPerBallStep_us": 1e6 * dry / args.steps / n, "runs": rows}, f, indent=1)


if __name__ == "__main__":
    main(sys.argv[1:])
    sys.exit(0)
