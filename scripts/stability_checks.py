"""The stiff-fluid servo checks of doc/method.md section 10 (items 4 and 6), as one run: how far msflow's
fluid-aware servo lets the lateral stress stray during a closed, coupled shear, and what water's modulus costs;
with --column, how its stress-controlled wall takes a load step on a closed soft column.

    OMP_NUM_THREADS=1 yade -n -x scripts/stability_checks.py [--steps 10000] [--moduli 6.32e6,2.2e9] [--json FILE]
    OMP_NUM_THREADS=1 yade -n -x scripts/stability_checks.py --column [--column-steps 20000]

--column: the oedometer column of msflow.oedometer_scene (1,000 balls, contacts a hundredth of the paper's), every
wall closed and held but the top, which msflow's servo holds at 10 kPa and then at 11 kPa; the paper's Ew, porosity
law, coupled every=1, no Darcy flow, NewtonIntegrator damping 0.2. Undrained, the step goes to the fluid by
M_f / (M_f + M), M_f = Ew / n: the mean pressure must settle there. Once with the servo counting the walls' own
springs as measured (the default) and once with the cell's spring M A^2 / V (``fluid_servo(measured=False)``):
the mean pressure's range over the last half of the run, and the top wall's stress error.

For each fluid modulus: the paper's loose box (185 balls, seed 1; BoxCell.fluid_servo()) and, at each modulus
given with --cylinder-moduli (default water's), the loose cylinder (seed 2, its own fluid servo), both
closed, `mode='coupled'` with the interval the engine chooses, sheared at 0.01 m/s for --steps DEM steps.
Prints the largest relative distance of the lateral stress from its 20 kPa target (the box: of either side
wall pair, read every 250 steps; the cylinder: of its total lateral stress), the interval the engine chose,
the mean pore pressure at the end and the run's wall time.
"""
import argparse
import json
import os
import sys
import time

from yade import O
from yade.wrapper import NewtonIntegrator

from msflow import MeasurementSphereFlowEngine, specimen
from msflow.paper import PAPER_FLUID_MODULUS

PAPER = PAPER_FLUID_MODULUS
CHUNK = 250
REPO = os.path.dirname(os.path.dirname(os.path.abspath((lambda: None).__code__.co_filename)))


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


def column_step(steps, measured, cache):
    """The load step on the closed column with the top on msflow's servo (module docstring): a dict."""
    from msflow import consolidation, oedometer_scene as scene
    modulus = scene.measured(cache)
    O.loadTmp("column")
    t0 = time.perf_counter()
    r = consolidation.closedLoadStep(modulus, PAPER, steps, measured=measured, chunk=CHUNK)
    late = r["means"][len(r["means"]) // 2:] or [float("nan")]
    top = [abs(e) for e in r["topErrors"][len(r["topErrors"]) // 2:]]
    return {"servo": "measured springs" if measured else "cell's spring", "theory": r["theory"],
            "final": r["means"][-1] if r["means"] else float("nan"), "late_min": min(late), "late_max": max(late),
            "worst_top_error": max(top, default=float("nan")), "stopped": r["stopped"],
            "range_all": (min(r["means"], default=float("nan")), max(r["means"], default=float("nan"))),
            "wall_s": time.perf_counter() - t0, "steps": steps}


def _column_line(r):
    return (f"  column, servo on the {r['servo']}: mean u - before {r['final']:.0f} Pa at the end (theory "
            f"{r['theory']:.0f}); over the last half {r['late_min']:.0f} .. {r['late_max']:.0f} Pa, over the run "
            f"{r['range_all'][0]:.0f} .. {r['range_all'][1]:.0f} Pa; top stress within {100 * r['worst_top_error']:.1f} % "
            f"of its goal over the last half; {r['wall_s']:.0f} s" + (f"; {r['stopped'][:300]}" if r["stopped"] else ""))


def _line(r):
    return (f"{r['cell']:>8} ({r['balls']} balls), Ew {r['fluidModulus']:.3g} Pa: lateral stress within "
            f"{100 * r['worst_lateral_deviation']:.1f} % of its target; every {r['every']}, {r['updates']} updates, "
            f"mean u {r['mean_u'] / 1e3:.1f} kPa at the end, {r['wall_s']:.1f} s")


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=10000)
    ap.add_argument("--moduli", default=f"{PAPER:.6g},2.2e9", help="the box's fluid moduli [Pa]")
    ap.add_argument("--cylinder-moduli", dest="cylinder", default="2.2e9", help="the cylinder's ('' for none)")
    ap.add_argument("--column", action="store_true", help="the load step on the closed soft column instead")
    ap.add_argument("--column-steps", dest="column_steps", type=int, default=20000)
    ap.add_argument("--cache", default=os.path.join(REPO, "results", "consolidation"), help="--column: the built column")
    ap.add_argument("--json")
    a = ap.parse_args(argv)
    if a.steps < CHUNK or a.column_steps < 2 * CHUNK:
        ap.error(f"--steps must be at least {CHUNK}, --column-steps {2 * CHUNK}")
    if a.column:
        from msflow import provenance
        print(provenance.header(REPO, ["yade", "-n", "-x", "scripts/stability_checks.py"] + list(argv)), flush=True)
        rows = []
        for measured in (True, False):
            rows.append(column_step(a.column_steps, measured, a.cache))
            print(_column_line(rows[-1]), flush=True)
        if a.json:
            with open(a.json, "w") as f:
                json.dump({"column": rows}, f, indent=1)
        return
    parse = lambda text: [float(v) for v in text.split(",") if v.strip()]
    rows = runs("box", parse(a.moduli), a.steps) + runs("cylinder", parse(a.cylinder), a.steps)
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"steps": a.steps, "runs": rows}, f, indent=1)


if __name__ == "__main__":
    main(sys.argv[1:])
    sys.exit(0)
