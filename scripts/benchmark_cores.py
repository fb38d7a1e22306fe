"""What this machine's cores give a split DEM, before any fluid: YADE's dry step of a saved box in one process
alone, in two independent processes at once, and split by yade.mpy (the master and 2 workers), in turns.

    /usr/bin/python3 scripts/benchmark_cores.py --box BOX [BOX ...] [--steps 200] [--rounds 3] [--doc doc/cores.md]

Every run is ``scripts/mpy_profile.py`` (the box held still, its controller taken out, no fluid engine, one core
thread per process); its wall time per step after 10 untimed steps is what is kept, the best of ``--rounds``. Of
two copies at once the slower is kept; where their timed windows do not overlap wholly, one ran partly alone, so
the ceiling below errs in the split's favour.

Two independent copies of the same run share nothing but the machine, so ``2 x alone / together`` is the most
any split into two halves could gain here (the ceiling): no halo, no master, no message. Issue 17's speed target
(the coupled step 1.6x faster with 2 workers than in one process) is set against it, and against mpy's own dry
split, which the fluid engine cannot make faster than it is.
"""
import argparse
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
PROFILE = os.path.join(HERE, "mpy_profile.py")
WALL = re.compile(r"mpy_profile: (\d+) process\(es\), rank 0: .* wall ([0-9.]+) ms per step")


def start(box, np_, steps):
    cmd = ["yade", "-n", "-x", PROFILE, box, "--np", str(np_), "--steps", str(steps)]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=dict(os.environ, OMP_NUM_THREADS="1"))


def wall(proc):
    """The rank-0 wall time per step [ms] a finished mpy_profile run printed (or an error with its output)."""
    text, _ = proc.communicate(timeout=3600)
    found = WALL.search(text)
    if proc.returncode != 0 or found is None:
        raise RuntimeError(f"{' '.join(proc.args)} failed ({proc.returncode}):\n{text[-3000:]}")
    return float(found.group(2))


def measure(box, steps, rounds):
    """Best-of-rounds ms per step: one process alone, each of two at once (the slower), mpy's split (3 ranks)."""
    best = {"alone": [], "together": [], "split": []}
    for k in range(rounds):
        best["alone"].append(wall(start(box, 1, steps)))
        pair = [start(box, 1, steps), start(box, 1, steps)]
        best["together"].append(max(wall(p) for p in pair))
        best["split"].append(wall(start(box, 3, steps)))
        print(f"round {k + 1}: " + ", ".join(f"{n} {v[-1]:.2f}" for n, v in best.items()) + " ms per step",
              flush=True)
    return {n: min(v) for n, v in best.items()}, best


def room(ceiling):
    """What the ceiling leaves of issue 17's 1.6x for everything a real split adds."""
    if ceiling < 1.6:
        return f"The target is above this machine's ceiling ({ceiling:.2f}x)."
    return (f"The ceiling leaves {100 * (ceiling / 1.6 - 1):.0f} % of the step for what a real split adds (the halo's "
            f"duplicated contacts, the master's process, mpy's messages).")


def section(box, rounds, best, all_rounds):
    alone, together, split = best["alone"], best["together"], best["split"]
    rows = "\n".join(f"| {n} | " + " | ".join(f"{v:.2f}" for v in all_rounds[n]) + f" | **{best[n]:.2f}** |"
                     for n in ("alone", "together", "split"))
    return f"""## {os.path.basename(box)}

| run | {" | ".join(f"round {k + 1}" for k in range(rounds))} | best |
|---|{"---|" * rounds}---|
{rows}

- **Two processes at once each run {together / alone:.2f}x slower than one alone**, so no split of the step into
  two halves can be more than **{2 * alone / together:.2f}x** faster here (the ceiling: no halo, no master, no message).
- **mpy's own dry split runs at {alone / split:.2f}x the one process's speed** ({split:.2f} against {alone:.2f} ms per
  step): YADE's DEM under yade.mpy, before msflow adds anything.
- {room(2 * alone / together)}

"""


def report(header, sections):
    return f"""# What two cores give a split DEM here

{header}
YADE's dry step (no fluid engine) of each box, held still, one core thread per process (`scripts/mpy_profile.py`),
ms per step after 10 untimed steps, the three runs in turns in each round:
*alone*, one process on the whole box; *together*, two independent copies of that run at once (the slower one),
which share nothing but the machine; *split*, yade.mpy with the master and 2 workers (the balls in two slabs).

Issue 17 asks for the coupled step 1.6x faster with 2 workers than in one process. The fluid's share can at best be
divided, so the coupled split step is no faster than mpy's dry split step, and no split at all beats the ceiling.

{"".join(sections)}"""


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--box", required=True, nargs="+", help="a saved box (e.g. a benchmark box of scripts/benchmark_engine.py)")
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--doc", default=os.path.join(REPO, "doc", "cores.md"))
    args = ap.parse_args()
    for box in args.box:
        if not os.path.exists(box):
            ap.error(f"no box at {box}: make one with scripts/benchmark_engine.py")
    if args.steps < 1 or args.rounds < 1:
        ap.error("--steps and --rounds must be at least 1")
    from msflow import provenance
    header = provenance.header(REPO, ["/usr/bin/python3", "scripts/benchmark_cores.py"] + sys.argv[1:])  # (at the start)
    sections = []
    for box in args.box:
        print(box, flush=True)
        sections.append(section(box, args.rounds, *measure(box, args.steps, args.rounds)))
    with open(args.doc, "w") as f:
        f.write(report(header, sections))
    print(f"wrote {args.doc}")


if __name__ == "__main__":
    sys.exit(main())
