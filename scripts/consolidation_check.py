"""One-dimensional consolidation with a stress-controlled, drained top wall, against Terzaghi (issue 12).

    yade -n -x scripts/consolidation_check.py [--multipliers 0.1,1,10,100,1000] [--dampings 0,0.2]

The column of :mod:`msflow.oedometer_scene` (1,000 balls at 10 kPa) takes a 1 kPa step on its top wall, which
the fluid drains through and msflow's servo holds at its TriaxialStressController's goal (--servo); every other
wall is held and closed. Ew is
set to each multiplier times the skeleton's constrained modulus M (measured first by the same step dry), the
porosity law, ``mode='auto'``, and the permeability such that T_v = 2 comes after --steps DEM steps. For
each case the script prints the interval auto chose, the pressure in the bottom tenth of the column over its
initial value u0 = M_f / (M_f + M) x step (M_f = Ew / n) at T_v 0.2, 0.5, 1, 2 next to Terzaghi's, the
largest pressure anywhere after T_v 0.01 over the step, the largest rise of the bottom's pressure, the
settlement at the end over the dry step's (msflow.consolidation) and the verdict: ok when the pressure never exceeds 1.2 x the step after T_v 0.01, never rises by more than 0.05 of
it, is within 0.05 of it by T_v 2 and within TOLERANCE of Terzaghi's at T_v 0.2, 0.5 and 1; the error if the
run stopped. --servo picks who moves the top wall: msflow's fluid-aware servo (default) or the plain
controller, which the engine's servo check stops once the fluid is a stiff spring on that wall. --engine
sets any other attribute of the engine (``--engine wallImages=True``). The table comes under a provenance
line (commit, command, date), ready for doc/method.md section 10.
"""
import argparse
import math
import os
import sys

from yade import O

from msflow import consolidation, engine_attributes, oedometer_scene as scene, provenance
from msflow.consolidation import CHECKS

REPO = os.path.dirname(os.path.dirname(os.path.abspath((lambda: None).__code__.co_filename)))
#: Largest distance of the bottom's u / u0 from Terzaghi's at T_v 0.2, 0.5 and 1 for a case to pass: the
#: spheres' grain-scale scatter in the bottom tenth (about 100 balls) is a few per cent of u0 at the paper's Ew.
TOLERANCE = 0.15


def arguments(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--multipliers", default="0.1,1,10,100,1000", help="Ew over the constrained modulus M")
    p.add_argument("--dampings", default="0,0.2", help="NewtonIntegrator damping during consolidation")
    p.add_argument("--law", default="porosity", choices=("paper", "porosity"))
    p.add_argument("--every", type=int, default=0, help="fluid update interval (0: auto's choice)")
    p.add_argument("--mode", default="auto")
    p.add_argument("--servo", default="msflow", choices=("msflow", "tsc"),
                   help="who moves the top wall: msflow's fluid-aware servo (BoxCell.fluid_servo) or the plain "
                        "TriaxialStressController (which the engine's servo check stops when the fluid is stiff)")
    p.add_argument("--steps", type=int, default=40000, help="DEM steps to T_v = 2")
    p.add_argument("--nBalls", type=int, default=1000)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--step", type=float, default=1e3, help="load step [Pa]")
    p.add_argument("--kn", type=float, default=None, help="contact stiffness [N/m] (default: oedometer_scene's)")
    p.add_argument("--frozen", action="store_true",
                   help="also Darcy's part alone: the column held still, a uniform pressure drained at the top")
    p.add_argument("--cache", default="results/consolidation", help="folder keeping the built column")
    p.add_argument("--engine", action="append", default=[], metavar="NAME=VALUE", help="any other engine attribute")
    args = p.parse_args(argv)
    args.engineExtra = engine_attributes.fromOptions(args.engine, p)
    return args


def consolidate(args, modulus, multiplier, damping):
    O.loadTmp("column")
    scene_dt = O.dt
    extra = args.engineExtra
    r = consolidation.run(modulus, multiplier * modulus, damping, step=args.step, steps=args.steps, law=args.law,
                          mode=args.mode, every=args.every, servo=args.servo, **extra)
    samples, exact = r["samples"], r["exact"]
    got = " / ".join(f"{samples[c]:.2f}" if c in samples else "-" for c in CHECKS)
    final = samples.get(2.0, math.nan) * r["u0"] / args.step
    close = all(c in samples and abs(samples[c] - exact[c]) <= TOLERANCE for c in CHECKS[:3])
    verdict = ("stopped" if r["error"] else
               "ok" if r["peak"] <= 1.2 and r["rise"] <= 0.05 and abs(final) <= 0.05 and close else "missed")
    dt = "" if r["dt"] == scene_dt else f", O.dt {r['dt']:.2g} s"
    print(f"| {multiplier:g} | {damping:g} | {r['mode']}, every={r['every']}{dt} | {got} "
          f"({' / '.join(f'{exact[c]:.2f}' for c in CHECKS)}) | {r['peak']:.3g} | {r['rise']:.3f} | {final:+.3f} | "
          f"{verdict} | {r['settlement']:.2f} | {r['seconds']:.0f} s |", flush=True)
    if r["error"]:
        print(f"    error: {r['error']}", flush=True)
    return verdict


def main(argv):
    args = arguments(argv)
    modulus = scene.measured(args.cache, args.nBalls, args.seed, args.kn or scene.KN, args.step)
    tsc = scene.controller()
    print(provenance.header(REPO, ["yade", "-n", "-x", "scripts/consolidation_check.py"] + list(argv)), flush=True)
    print(f"column: {args.nBalls} balls, height {scene.height(tsc):.4f} m, porosity {scene.porosity(tsc):.3f}, "
          f"O.dt {O.dt:.3g} s; constrained modulus M {modulus:.3g} Pa (dry step of {args.step:g} Pa)", flush=True)
    print("| Ew / M | damping | interval | bottom u/u0 at T_v 0.2 / 0.5 / 1 / 2 (Terzaghi) | max u / step after T_v 0.01 "
          "| largest rise of the bottom's u / step | bottom u / step at T_v 2 | verdict | settlement at T_v 2 / dry step's "
          "| wall time |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    verdicts = [consolidate(args, modulus, float(m), float(d))
                for d in args.dampings.split(",") for m in args.multipliers.split(",")]
    print(f"{verdicts.count('ok')} of {len(verdicts)} cases met the targets")
    if args.frozen:
        O.loadTmp("column")
        r = consolidation.frozen(modulus, steps=args.steps, law=args.law)
        print("Darcy alone (the column held still, Ew = M, a uniform pressure drained at the top): bottom u / u0 "
              + ", ".join(f"{r['samples'][c]:.3f} at T_v {c:g} (Terzaghi {r['exact'][c]:.3f})" for c in r["samples"]))


main(sys.argv[1:])
