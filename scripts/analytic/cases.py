"""The suite's cases: each runs its methods on one packing and returns its rows, ready for JSON.

Every row has *method*, *error* (the case's headline error), *ns* (wall time per ball and DEM step) and
*perturbed* (the run at Ew x (1 + 1e-6)); the case adds its own figures.
"""
import time

from yade import O

from msflow import (accuracy, comparison_methods, consolidation, flowengine_consolidation, oedometer_scene as scene,
                    skempton, specimen)
from msflow.paper import PAPER_FLUID_MODULUS

EW = PAPER_FLUID_MODULUS
PERTURBATION = 1e-6
DSIG = 2000.0

MSFLOW = "msflow"
SKEMPTON_METHODS = [
    ("msflow lumped", dict(mode="lumped")),
    ("msflow undrained", dict(mode="undrained")),
    ("msflow auto", dict(mode="auto")),
    ("msflow coupled every=1", dict(mode="coupled", every=1)),
    ("msflow coupled every=5", dict(mode="coupled", every=5)),
    ("FlowEngine default", dict(kind="flowengine", preset="default")),
    ("FlowEngine finest", dict(kind="flowengine", preset="finest")),
]
#: The methods run again at Ew x (1 + 1e-6) with --perturb.
PERTURBED = ("msflow coupled every=1", "FlowEngine default")


def _with_modulus(method, fluidModulus):
    m = dict(method)
    m["fluidModulus"] = fluidModulus
    return m


def skempton_case(args, say):
    """B of the dense box for each method against its own formula (:mod:`msflow.skempton`)."""
    steps = 600 if args.quick else 30000
    spec = specimen.prepare("box", "dense", seed=1)
    skempton.save()
    cell, ids = spec.cell, spec.ball_ids
    clock = time.time()
    strain, _, _ = skempton.load_step(cell, ids, True, None, dsig=DSIG, steps=steps)
    dry = (time.time() - clock) / (len(ids) * steps) * 1e9
    k = DSIG / strain
    say(f"skempton: dense box, {len(ids)} balls, rattlers held; dry step: strain {strain:.3g}, K_skel {k:.3g} Pa, "
        f"{dry:.0f} ns per ball-step")
    runs = [(name, _with_modulus(m, EW), False) for name, m in SKEMPTON_METHODS]
    if args.perturb:
        runs += [(name, _with_modulus(m, EW * (1 + PERTURBATION)), True) for name, m in SKEMPTON_METHODS
                 if name in PERTURBED]
    rows = []
    for name, method, perturbed in runs:
        clock = time.time()
        _, history, fluid = skempton.load_step(cell, ids, True, method, dsig=DSIG, steps=steps)
        seconds = time.time() - clock
        b = history[-1] / DSIG
        if method.get("kind") == "flowengine":
            n = comparison_methods.porosity(cell, ids)
            formula, chosen = 1 / (1 + n * k / fluid.fluidBulkModulus), ""
        else:
            formula, chosen = 1 / (1 + k / fluid.fluidModulus), f"{fluid.chosenMode}, every={fluid.chosenEvery}"
        row = dict(method=name, B=b, formula=formula, error=accuracy.skempton_error(b, formula), chosen=chosen,
                   ns=seconds / (len(ids) * steps) * 1e9, history=history, perturbed=perturbed)
        rows.append(row)
        say(f"  {name}{' (Ew x (1 + 1e-6))' if perturbed else ''}: B {b:.5f}, formula {formula:.5f}, "
            f"error {row['error']:.2e}, {chosen or 'FlowEngine'}, {row['ns']:.0f} ns per ball-step ({seconds:.0f} s)")
    return dict(balls=len(ids), K_skel=k, dsig=DSIG, steps=steps, dry_ns=dry, rows=rows)


def _multipliers(text, modulus):
    """The fluid moduli of --multipliers: numbers times M, or 'paper' for the paper's Ew."""
    return [(w, EW if w == "paper" else float(w) * modulus) for w in text.split(",")]


def _terzaghi_row(name, r, modulus, stiffness, balls, steps, **extra):
    """A run's record: what the errors are computed from (the report computes them again, so that a change of
    a measure needs no new run), and the errors as they were at the run, for the progress line."""
    errors = accuracy.terzaghi_errors(r["history"], 1e3, modulus, stiffness, r["h0"])
    return dict(method=name, error=errors["U_mean"], errors=errors, chosen=f"{r['mode']}, every={r['every']}",
                ns=r["running"] / (balls * steps) * 1e9, dt=r["dt"], failed=r["error"], history=r["history"],
                h0=r["h0"], stiffness=stiffness, seconds=r["seconds"], **extra)


def terzaghi_case(args, say):
    """The column's consolidation for each Ew and damping, msflow and FlowEngine (module docstring)."""
    # T_v 1 after 20,000 steps, as in consolidation_check.py (T_v 2 after 40,000); the run ends just past T_v 1
    timeFactor = 1.05
    steps = 400 if args.quick else int(20000 * timeFactor * args.slowdown)
    readings = 40 if args.quick else 400
    dampings = args.dampings.split(",")[:1 if args.quick else None]
    multipliers = ",".join(args.multipliers.split(",")[:1 if args.quick else None])
    modulus = scene.measured(args.cache)
    tsc = scene.controller()
    n, balls = scene.porosity(tsc), len(scene.ballIds())
    O.loadTmp("column")
    clock = time.time()
    O.run(steps // 4, True)
    dry = (time.time() - clock) / (balls * (steps // 4)) * 1e9
    say(f"terzaghi: column of {balls} balls, porosity {n:.3f}, M {modulus:.3g} Pa, O.dt {O.dt:.3g} s, "
        f"dry {dry:.0f} ns per ball-step")
    rows = []
    for damping in (float(d) for d in dampings):
        for word, fluidModulus in _multipliers(multipliers, modulus):
            group = dict(multiplier=word, fluidModulus=fluidModulus, damping=damping, slowdown=args.slowdown)
            moduli = [(fluidModulus, False)] + ([(fluidModulus * (1 + PERTURBATION), True)] if args.perturb else [])
            dts, auto = [], None
            for name, kw in (("msflow auto", dict(mode="auto")),
                             ("msflow coupled every=1", dict(mode="coupled", every=1)),
                             ("msflow coupled every=5", dict(mode="coupled", every=5))):
                for ew, perturbed in moduli:
                    if perturbed and name not in PERTURBED:
                        continue
                    if name == "msflow coupled every=1" and not perturbed and auto == ("coupled", 1):
                        rows.append(dict(rows[-1], method=name, same_as="msflow auto", **group))
                        continue  # auto's own run: the same engine settings
                    O.loadTmp("column")
                    r = consolidation.run(modulus, ew, damping, steps=steps, timeFactor=timeFactor, law="porosity",
                                          readings=readings, **kw)
                    if name == "msflow auto" and not perturbed:
                        auto = (r["mode"], r["every"])
                    dts.append(r["dt"])
                    rows.append(_terzaghi_row(name, r, modulus, ew / n, balls, steps, perturbed=perturbed, **group))
                    _say_row(say, rows[-1])
            for preset in ("default", "finest"):
                name = "FlowEngine " + preset
                for ew, perturbed in moduli:
                    if perturbed and name not in PERTURBED:
                        continue
                    r = flowengine_consolidation.run(modulus, ew, damping, preset, steps=steps, timeFactor=timeFactor,
                                                     dt=min(dts), readings=readings)
                    rows.append(_terzaghi_row(name, r, modulus, ew / n, balls, steps, perturbed=perturbed,
                                              conductivity=r["conductivity"], factor=r["factor"], **group))
                    _say_row(say, rows[-1])
    return dict(balls=balls, porosity=n, M=modulus, steps=steps, timeFactor=timeFactor, slowdown=args.slowdown,
                dt=O.dt, dry_ns=dry, rows=rows)


def _say_row(say, row):
    e = row["errors"]
    say(f"  Ew {row['multiplier']} x M, damping {row['damping']:g}, {row['method']}"
        f"{' (Ew x (1 + 1e-6))' if row['perturbed'] else ''}: {row['chosen']}; U from the mean {e['U_mean']:.3f}, "
        f"from the settlement {e['U_settlement']:.3f}, bottom error {e['bottom_error']:.3f}, t50 {e['t50']:.3f}, "
        f"oscillation {e['oscillation']:.3f}, {row['ns']:.0f} ns per ball-step ({row['seconds']:.0f} s)"
        + (f"; stopped: {row['failed']}" if row["failed"] else ""))


CASES = {"skempton": skempton_case, "terzaghi": terzaghi_case}
