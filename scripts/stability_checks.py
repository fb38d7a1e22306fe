"""The stiff-fluid servo checks of doc/method.md section 10 (items 4 and 6), as one run: how far msflow's
fluid-aware servo lets the lateral stress stray during a closed, coupled shear, and what water's modulus costs.

    OMP_NUM_THREADS=1 yade -n -x scripts/stability_checks.py [--steps 10000] [--moduli 6.32e6,2.2e9] [--json FILE]

For each fluid modulus: the paper's loose box (185 balls, seed 1; BoxCell.fluid_servo()) and, at each modulus
given with --cylinder-moduli (default water's), the loose cylinder (seed 2, its own fluid servo), both
closed, `mode='coupled'` with the interval the engine chooses, sheared at 0.01 m/s for --steps DEM steps.
Prints the largest relative distance of the lateral stress from its 20 kPa target (the box: of either side
wall pair, read every 250 steps; the cylinder: of its total lateral stress), the interval the engine chose,
the mean pore pressure at the end and the run's wall time.
"""
import argparse
import json
import sys
import time

from yade import O
from yade.wrapper import NewtonIntegrator

from msflow import MeasurementSphereFlowEngine, specimen
from msflow.paper import PAPER_FLUID_MODULUS

PAPER = PAPER_FLUID_MODULUS
CHUNK = 250


def with_engine(**kw):
    fluid = MeasurementSphereFlowEngine(label="fluid", verbose=False, mode="coupled", **kw)
    engines = list(O.engines)
    engines.insert([k for k, e in enumerate(engines) if isinstance(e, NewtonIntegrator)][0], fluid)
    O.engines = engines
    return fluid


def sheared(cell, fluid, steps, deviation):
    """Shear at 0.01 m/s for *steps*; the worst of deviation() read every CHUNK steps, and the wall time."""
    cell.start_shear(0.01)
    worst, t0 = 0.0, time.perf_counter()
    for _ in range(steps // CHUNK):
        O.run(CHUNK, True)
        worst = max(worst, deviation())
    return {"worst_lateral_deviation": worst, "every": fluid.chosenEvery, "mean_u": fluid.meanPressure(),
            "wall_s": time.perf_counter() - t0, "updates": fluid.updates}


def runs(kind, moduli, steps):
    """The closed, coupled shear of *kind* ('box': the loose box on BoxCell.fluid_servo(), seed 1; 'cylinder': the
    loose cylinder on its own servo, seed 2) at each of *moduli*, from one prepared specimen."""
    if not moduli:
        return []
    spec = specimen.prepare(kind, "loose", seed=1 if kind == "box" else 2)
    O.saveTmp("stability-" + kind)
    out = []
    for ew in moduli:
        O.loadTmp("stability-" + kind)
        cell = spec.cell
        fluid = with_engine(fluidModulus=ew)
        if kind == "box":
            cell.fluid_servo()

        def deviation():
            if kind == "cylinder":
                return abs(cell.lateral_stress() / cell.target - 1)
            s = cell.wall_stresses()
            return max(abs(s["x"] / cell.target - 1), abs(s["z"] / cell.target - 1))
        out.append(dict(cell=kind, balls=len(spec.ball_ids), fluidModulus=ew, **sheared(cell, fluid, steps, deviation)))
        print(_line(out[-1]), flush=True)
    return out


def _line(r):
    return (f"{r['cell']:>8} ({r['balls']} balls), Ew {r['fluidModulus']:.3g} Pa: lateral stress within "
            f"{100 * r['worst_lateral_deviation']:.1f} % of its target; every {r['every']}, {r['updates']} updates, "
            f"mean u {r['mean_u'] / 1e3:.1f} kPa at the end, {r['wall_s']:.1f} s")


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=10000)
    ap.add_argument("--moduli", default=f"{PAPER:.6g},2.2e9", help="the box's fluid moduli [Pa]")
    ap.add_argument("--cylinder-moduli", dest="cylinder", default="2.2e9", help="the cylinder's ('' for none)")
    ap.add_argument("--json")
    a = ap.parse_args(argv)
    if a.steps < CHUNK:
        ap.error(f"--steps must be at least {CHUNK}")
    parse = lambda text: [float(v) for v in text.split(",") if v.strip()]
    rows = runs("box", parse(a.moduli), a.steps) + runs("cylinder", parse(a.cylinder), a.steps)
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"steps": a.steps, "runs": rows}, f, indent=1)


if __name__ == "__main__":
    main(sys.argv[1:])
    sys.exit(0)
