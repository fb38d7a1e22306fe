"""Cost of the membership stage (candidate lists and their refresh) per ball, by what the balls do, at 2,000 to
100,000 balls: the rebuild pathology of issue 13, measured on the core alone (no YADE).

    OMP_NUM_THREADS=1 python3 scripts/benchmark_membership.py [--sizes 2000,20000,100000] [--rounds 30] [--json out.json]
                                                             [--doc doc/candidate-lists.md]

For each size, one relaxed random packing (solid fraction 0.58, radius 5 mm, six walls, the paper's fluid) and
one core per scenario, all started from it; the scenarios are stepped in turns, round after round, so that a
drifting machine slows them alike:

  creep      every ball creeps by 1e-4 R: the lists are only refreshed (the baseline of the ratios);
  one fast   in addition one ball jumps 0.3 R (3 skins) per update: it alone is searched again;
  1 % fast   1 % of the balls jump 0.3 R per update;
  all drift  every ball moves 0.06 R per update: a full rebuild every other update at the smallest skin,
             fewer as the skin widens;
  far ball   one ball 1 km away, flying off 1 m per update.

Run on the build of the commit before the local rebuilds (ea35007), 20,000 balls, 10 rounds: one fast ball
or 1 % of them rebuilt every list at every update (1.5 us per ball, 14x a refresh), and the far ball, which
then sized the cell grid, cost 53 us per ball per update (466x). On commit 968a5ea (each ball's 27 cells of a
full reach searched in the balls' order, the found balls sorted by std::sort), a full rebuild cost 1.64, 1.75
and 2.06 us per ball at 2,000, 20,000 and 100,000 balls, 9.1, 8.8 and 8.6x a refresh.

Prints, per size and scenario, the membership time per ball per update [us] (median, and mean: the cost a
run pays, rebuilds included), the mean's ratio to creep's median, the median of the updates that rebuilt every
list and its ratio to the median of the same scenario's other updates (a refresh of lists as long), the full and local rebuilds per 100 updates and the skin the lists ended with
[mean radii]; --json writes the same, --doc a markdown page of it with the commit, command and date.
"""
import argparse
import json
import math
import os
import sys

import numpy as np

import msflow
from msflow import _core
from msflow.paper import PAPER_FLUID_MODULUS, PAPER_PERMEABILITY

R = 0.005
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENARIOS = ("creep", "one fast", "1 % fast", "all drift", "far ball")


def packing(n, seed):
    side = (n * 4 / 3 * math.pi * R**3 / 0.58) ** (1 / 3)
    pos, radii, _ = _core.relaxedPacking(n, np.zeros(3), np.full(3, side), R, 0.0, seed, 300)
    lo, hi = np.zeros(3), np.full(3, side)
    planes = (np.array([lo, hi, lo, hi, lo, hi]), np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1],
                                                             [0, 0, -1]], float))
    return pos, radii, planes


def motion(name, pos, rng, update):
    """The next positions of scenario *name* from *pos*."""
    new = pos + rng.normal(0, 1e-4 * R, pos.shape)
    n = len(pos)
    if name == "one fast":
        new[update % n] += 0.3 * R * np.array([1.0, 0, 0])
    elif name == "1 % fast":
        jump = rng.normal(0, 1, (n // 100, 3))
        new[rng.choice(n, n // 100, replace=False)] += 0.3 * R * jump / np.linalg.norm(jump, axis=1)[:, None]
    elif name == "all drift":
        new[:, 0] += 0.06 * R
    elif name == "far ball":
        new[-1] = pos[-1] + np.array([1.0, 0, 0])
    return new


def measure(n, rounds, seed=1):
    pos, radii, planes = packing(n, seed)
    runs = {}
    for name in SCENARIOS:
        p = pos.copy()
        if name == "far ball":
            p[-1] = np.full(3, 1e3)
        core = msflow.FluidCore(fluidModulus=PAPER_FLUID_MODULUS, permeability=PAPER_PERMEABILITY)
        core.setBalls(p, radii)
        core.setWalls(planes=planes)
        core.step(p, 1e-6, planes[0])  # the first search, not timed
        runs[name] = dict(core=core, pos=p, rng=np.random.default_rng(seed), times=[],
                          start=core.diagnostics())
    for update in range(rounds):
        for name in SCENARIOS:
            r = runs[name]
            r["pos"] = motion(name, r["pos"], r["rng"], update)
            before = r["core"].diagnostics()["membershipRebuilds"]
            r["core"].step(r["pos"], 1e-6, planes[0])
            d = r["core"].diagnostics()
            r["times"].append(d["timeMembership"])
            r.setdefault("full", []).append(d["membershipRebuilds"] > before)
    out = {}
    for name in SCENARIOS:
        r = runs[name]
        d, d0 = r["core"].diagnostics(), r["start"]
        t, full = np.array(r["times"]), np.array(r["full"])
        out[name] = dict(us_per_ball=1e6 * float(np.median(t)) / n, mean_us_per_ball=1e6 * float(t.mean()) / n,
                         rebuild_us_per_ball=1e6 * float(np.median(t[full])) / n if full.any() else None,
                         refresh_us_per_ball=1e6 * float(np.median(t[~full])) / n if (~full).any() else None,
                         full_per_100=100.0 * (d["membershipRebuilds"] - d0["membershipRebuilds"]) / rounds,
                         local_per_100=100.0 * (d.get("membershipLocalRebuilds", 0) - d0.get("membershipLocalRebuilds", 0))
                         / rounds, skin=d.get("skin", math.nan))  # .get: an older build's core, for comparison
    base = out["creep"]["us_per_ball"]  # the median: a refresh, undisturbed
    for name in SCENARIOS:
        out[name]["ratio"] = out[name]["mean_us_per_ball"] / base
        # against a refresh of the same lists (the same skin), where the scenario had one
        rebuild, refresh = out[name]["rebuild_us_per_ball"], out[name]["refresh_us_per_ball"]
        out[name]["rebuild_ratio"] = rebuild / refresh if rebuild is not None and refresh is not None else math.nan
    return out


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", default="2000,20000,100000")
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--json")
    ap.add_argument("--doc", help="write a markdown page of the results here")
    a = ap.parse_args(argv)
    results = {"threads": _core.threads(), "rounds": a.rounds, "sizes": {}}
    print(f"membership stage per ball per update, {a.rounds} rounds in turns, {_core.threads()} thread(s)")
    print(f"{'balls':>7} {'scenario':<10} {'median':>8} {'mean':>8} {'x creep':>8} {'rebuild':>8} {'x refr.':>8} "
          f"{'full/100':>9} {'local/100':>10} {'skin [R]':>9}")
    for n in (int(s) for s in a.sizes.split(",")):
        res = measure(n, a.rounds)
        results["sizes"][n] = res
        for name, r in res.items():
            rebuild = (f"{r['rebuild_us_per_ball']:8.3f} {r['rebuild_ratio']:8.2f}" if r["rebuild_us_per_ball"] is not None
                       else f"{'-':>8} {'-':>8}")
            print(f"{n:>7} {name:<10} {r['us_per_ball']:8.3f} {r['mean_us_per_ball']:8.3f} {r['ratio']:8.2f} {rebuild} "
                  f"{r['full_per_100']:9.0f} {r['local_per_100']:10.0f} {r['skin']:9.3f}", flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(results, f, indent=1)
    if a.doc:
        with open(a.doc, "w") as f:
            f.write(page(results, ["OMP_NUM_THREADS=1", "python3", "scripts/benchmark_membership.py"] + argv))


def page(results, command):
    """The markdown page of *results*: what was measured, and one table row per size and scenario."""
    from msflow import provenance
    lines = ["# The candidate lists' cost by what the balls do", "", provenance.header(REPO, command),
             __doc__.split("\n\n", 2)[2].split("\nPrints,")[0].strip(), "",
             f"Membership stage per ball per update [us], {results['rounds']} rounds in turns, "
             f"{results['threads']} thread(s). 'x creep': the mean over creep's median (a refresh); 'rebuild': the "
             "median of the updates that rebuilt every list, 'x refresh' over the median of the same scenario's "
             "other updates (lists as long); rebuilds per 100 updates; the skin the lists ended with [mean radii].", "",
             "| balls | scenario | median | mean | x creep | rebuild | x refresh | full / 100 | local / 100 | skin |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for n, res in results["sizes"].items():
        for name, r in res.items():
            rebuild = (f"{r['rebuild_us_per_ball']:.3f} | {r['rebuild_ratio']:.1f}" if r["rebuild_us_per_ball"] is not None
                       else "- | -")
            lines.append(f"| {int(n):,} | {name} | {r['us_per_ball']:.3f} | {r['mean_us_per_ball']:.3f} | "
                         f"{r['ratio']:.2f} | {rebuild} | {r['full_per_100']:.0f} | {r['local_per_100']:.0f} | "
                         f"{r['skin']:.3f} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main(sys.argv[1:])
