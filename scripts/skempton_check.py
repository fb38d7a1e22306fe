"""Skempton's B of the paper's loose box specimen, drained and undrained, per engine mode.

    yade -n -x scripts/skempton_check.py
    yade -n -x scripts/skempton_check.py --sweep 1,10,30,100,350,1000 [--state dense]

A 2 kPa isotropic load step on the consolidated box (185 balls, six walls, 20 kPa) is applied three ways:
without fluid, to measure the skeleton's bulk modulus K; with a lumped cell; and with the full coupled
method at every = 1, 5 and 20, with and without the cell-volume constraint. For each the script prints the box strain, the mean pore pressure and B
against 1 / (1 + K / Ew), and the pressure history every 5,000 steps. It does all of that twice: with the
rattlers (balls that touch nothing) free, and with them held in every step, as the tests hold them.

With --sweep, the box (--state, dense by default) takes the step instead at each multiple of the paper's Ew
given, coupled, its walls on msflow's fluid-aware servo (the plain controller is stopped by the servo check
from 30 x up) and its rattlers held, and the script prints a table of B against 1 / (1 + K_skel / Ew) under a
provenance line (doc/method.md section 10). On the loose box the stiff fluid turns the skeleton's creep into
pressure and B is the creep's, not the formula's (doc/method.md section 10, item 6).
"""
import argparse
import os
import sys
import time

from msflow import provenance, skempton, specimen
from msflow.paper import PAPER_FLUID_MODULUS

EW, DSIG, STEPS = PAPER_FLUID_MODULUS, 2000.0, 30000


def load_step(cell, held, servo=False, **fluid_kw):
    return skempton.load_step(cell, spec.ball_ids, held, fluid_kw or None, servo=servo, dsig=DSIG, steps=STEPS)


def sweep(multipliers, state):
    """B of the *state* box at each multiple of the paper's Ew, against the formula with K_skel measured dry."""
    strain, _, _ = load_step(spec.cell, True, servo=True)
    k = DSIG / strain
    print(f"{state} box, {len(spec.ball_ids)} balls, rattlers held, a {DSIG:g} Pa isotropic step on msflow's servo, "
          f"{STEPS} steps, paper law, mode coupled; dry: box strain {strain:.3g}, K_skel {k:.3g} Pa", flush=True)
    print("| Ew / paper's | Ew [Pa] | B | 1 / (1 + K_skel / Ew) | B / formula | interval | wall time |")
    print("|---|---|---|---|---|---|---|")
    for m in multipliers:
        clock = time.time()
        _, history, fluid = load_step(spec.cell, True, servo=True, mode="coupled", fluidModulus=m * EW)
        b, expected = history[-1] / DSIG, 1 / (1 + k / (m * EW))
        print(f"| {m:g} | {m * EW:.3g} | {b:.4f} | {expected:.4f} | {b / expected:.3f} | {fluid.chosenEvery} "
              f"| {time.time() - clock:.0f} s |", flush=True)


def modes():
    """The engine's modes and intervals on the loose box, rattlers free and held (the original check)."""
    runs = [("lumped", dict(mode="lumped"))]
    for every in (1, 5, 20):
        runs.append((f"coupled, every {every}", dict(mode="coupled", every=every)))
        runs.append((f"coupled, every {every}, no cell-volume constraint", dict(mode="coupled", every=every, cellVolumeConstraint=False)))
    for held in (False, True):
        print(f"-- rattlers {'held' if held else 'free'}")
        strain, _, _ = load_step(spec.cell, held)
        k = DSIG / strain
        expected = 1 / (1 + k / EW)
        print(f"drained: box strain {strain:.3g}, K_skel {k:.3g} Pa; expected B = 1/(1 + K/Ew) = {expected:.4f}")
        for label, kw in runs:
            strain, history, _ = load_step(spec.cell, held, **kw)
            print(f"{label:>46}: box strain {strain:.3g}, u {history[-1]:.1f} Pa, B {history[-1] / DSIG:.4f} "
                  f"({history[-1] / DSIG / expected:.2f} x expected); u every 5000 steps {history}")


ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--sweep", default=None, help="multiples of the paper's Ew, comma-separated (a table of B)")
ap.add_argument("--state", default=None, choices=("loose", "dense"), help="the box (default: loose; dense with --sweep)")
args = ap.parse_args(sys.argv[1:])
state = args.state or ("dense" if args.sweep else "loose")
REPO = os.path.dirname(os.path.dirname(os.path.abspath((lambda: None).__code__.co_filename)))
print(provenance.header(REPO, ["yade", "-n", "-x", "scripts/skempton_check.py"] + sys.argv[1:]), flush=True)
spec = specimen.prepare("box", state, seed=1)
skempton.save()
if args.sweep:
    sweep([float(m) for m in args.sweep.split(",")], state)
else:
    modes()
sys.exit(0)
