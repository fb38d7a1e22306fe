"""The suite's cases: each runs its methods on one packing and returns its rows, ready for JSON.

Every row has *method*, *error* (the case's headline error), *ns* (wall time per ball and DEM step) and
*perturbed* (the run at Ew x (1 + 1e-6)); the case adds its own figures.
"""
import time

from yade import O
from yade.wrapper import NewtonIntegrator

from msflow import (accuracy, comparison_methods, comparison_runs, consolidation, engine_list,
                    flowengine_consolidation, imposed_compression, mandel_scene, oedometer_scene as scene, seepage,
                    skempton, specimen)
from msflow.engine import MeasurementSphereFlowEngine
from msflow.paper import PAPER_FLUID_MODULUS

from analytic.box_specimens import box_specimen
from analytic.ensemble_case import ensemble_case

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


def _dry_ns(saved, balls, steps):
    """Wall time [ns] per ball and DEM step of *steps* dry steps of the scene saved as *saved* (loaded first)."""
    O.loadTmp(saved)
    clock = time.time()
    O.run(steps, True)
    return (time.time() - clock) / (balls * steps) * 1e9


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
    dry = _dry_ns("column", balls, steps // 4)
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
                                          readings=readings, **kw, **args.engineExtra)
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


SEEPAGE_METHODS = [("msflow auto", dict(mode="auto")), ("msflow coupled every=1", dict(mode="coupled", every=1)),
                   ("msflow coupled every=5", dict(mode="coupled", every=5)), ("FlowEngine default", "default"),
                   ("FlowEngine finest", "finest")]


def _seepage_run(name, settings, ew, stiffness, steps, readings):
    """One method's seepage run on the column saved as 'column' (msflow.seepage): its row's measures."""
    O.loadTmp("column")
    tsc = scene.controller()
    engine = []
    if name.startswith("FlowEngine"):
        reference = flowengine_consolidation.conductivity(tsc, settings)
        O.loadTmp("column")
        tsc = scene.controller()

        def attach(k):
            engine.append(flowengine_consolidation.attach(tsc, settings, ew, flowengine_consolidation.REFERENCE_FACTOR
                                                          * k / reference))
            return engine[0].averagePressure
    else:
        def attach(k):
            engine.append(MeasurementSphereFlowEngine(label="fluid", verbose=False, pressureLaw="porosity",
                                                      fluidModulus=ew, permeability=k, drainedWalls=[tsc.wall_top_id],
                                                      **settings))
            engine_list.insert_before(engine[0], NewtonIntegrator)
            return engine[0].meanPressure
    r = imposed_compression.run(attach, stiffness, steps=steps, readings=readings)
    chosen = "-" if name.startswith("FlowEngine") else f"{engine[0].chosenMode}, every={engine[0].chosenEvery}"
    return r, chosen


def seepage_case(args, say):
    """The column compressed at an imposed uniform rate, drained at the top: each method's mean pressure against
    the exact transient and steady mean (:mod:`msflow.seepage`): the fluid alone, without the skeleton."""
    steps, readings = (400, 8) if args.quick else (20000, 80)
    scene.measured(args.cache)
    tsc = scene.controller()
    n, balls = scene.porosity(tsc), len(scene.ballIds())
    dry = _dry_ns("column", balls, steps // 4)
    say(f"seepage: column of {balls} balls, porosity {n:.3f}, O.dt {O.dt:.3g} s, Ew the paper's, porosity law")
    runs = [(name, m, EW, False) for name, m in SEEPAGE_METHODS]
    if args.perturb:
        runs += [(name, m, EW * (1 + PERTURBATION), True) for name, m in SEEPAGE_METHODS if name in PERTURBED]
    rows = []
    for name, settings, ew, perturbed in runs:
        r, chosen = _seepage_run(name, settings, ew, ew / n, steps, readings)
        e = seepage.errors(r["history"])
        rows.append(dict(method=name, chosen=chosen, error=e["transient"], steady=e["steady"], history=r["history"],
                         permeability=r["permeability"], ns=r["running"] / (balls * steps) * 1e9,
                         perturbed=perturbed))
        say(f"  {name}{' (Ew x (1 + 1e-6))' if perturbed else ''}: {chosen}; transient error {e['transient']:.4f}, "
            f"steady mean {e['steady']:+.4f}, {rows[-1]['ns']:.0f} ns per ball-step")
    return dict(balls=balls, porosity=n, steps=steps, dry_ns=dry, rows=rows)


#: Permeabilities of the drainage sweep [m/s]: five decades around the box's drainage time at the shear's rate.
SWEEP_PERMEABILITIES = (1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2)


def _drained_platens(path):
    """The ids of the bottom and top platens of the box saved at *path*."""
    spec = specimen.load(path)
    return [spec.cell.bottom_id, spec.cell.top_id]


def sweep_case(args, say):
    """The loose box's undrained shear with its platens drained, at permeabilities over five decades: the final
    mean pore pressure must fall monotonically from the closed cell's (undrained) to 0 (drained)."""
    strain = 0.002 if args.quick else 0.02
    ks = SWEEP_PERMEABILITIES[::5] if args.quick else SWEEP_PERMEABILITIES
    path = box_specimen("loose", 1, args.cache)
    platens = _drained_platens(path)
    runs = [("undrained reference", dict(kind="msflow", mode="coupled", every=1), None),
            ("dry", dict(kind="dry"), None)]
    for k in ks:
        for name, m in (("msflow coupled every=1", dict(mode="coupled", every=1)), ("msflow auto", dict(mode="auto"))):
            runs.append((name, dict(kind="msflow", permeability=k, drainedWalls=platens, **m), k))
    rows = []
    for name, method, k in runs:
        out = comparison_runs.shear(path, method, strain, points=20, stress_factor=None)
        last = out["rows"][-1]
        chosen = f"{out.get('chosen_mode', '-')}, every={out.get('chosen_every', '-')}" if method["kind"] == "msflow" \
            else "-"
        rows.append(dict(method=name, permeability=k, u=last["u"], p_eff=last["p_eff"], q=last["q"],
                         axial_strain=last["axial_strain"], status=out["status"], message=out["message"], chosen=chosen,
                         drainage=out.get("drainage_number"), why=out.get("why", ""), ns=out["ns_per_ball_step"],
                         balls=out["balls"], curve=[(r["axial_strain"], r["u"]) for r in out["rows"]]))
        say(f"  {name}{f', k {k:g} m/s' if k else ''}: {chosen}; u {last['u']:.0f} Pa, p' {last['p_eff']:.0f} Pa "
            f"at axial strain {last['axial_strain']:.4f}, {out['status']}, {rows[-1]['ns']:.0f} ns per ball-step")
    return dict(strain=strain, balls=rows[0]["balls"], rows=rows,
                dry_ns=next(r["ns"] for r in rows if r["method"] == "dry"))


MANDEL_METHODS = [("msflow auto", ("msflow", dict(mode="auto"))),
                  ("msflow coupled every=1", ("msflow", dict(mode="coupled", every=1))),
                  ("msflow coupled every=5", ("msflow", dict(mode="coupled", every=5))),
                  ("FlowEngine default", ("flowengine", "default")), ("FlowEngine finest", ("flowengine", "finest"))]


def mandel_case(args, say):
    """Mandel's problem on the column (:mod:`msflow.mandel_scene`): the centre's overshoot and its time against
    Mandel's, for each method and NewtonIntegrator damping, the skeleton's nu and G from a dry step."""
    steps, readings, dry_steps = (800, 20, 2000) if args.quick else (40000, 200, 20000)
    dampings = [float(d) for d in args.dampings.split(",")[:1 if args.quick else None]]
    scene.measured(args.cache)
    O.loadTmp("column")
    tsc = mandel_scene.configure(scene.controller())
    balls, half = len(scene.ballIds()), 0.5 * mandel_scene.width(tsc)
    dry = _dry_ns("mandel", balls, steps // 4)
    elastic = mandel_scene.skeleton(1e3, steps=dry_steps)
    say(f"mandel: column of {balls} balls, half-width {half:.4f} m; dry plane-strain step: nu {elastic[0]:.3f}, "
        f"E {elastic[1]:.3g} Pa, G {elastic[2]:.3g} Pa, K {elastic[3]:.3g} Pa; dry {dry:.0f} ns per ball-step")
    rows = []
    for damping in dampings:
        runs = [(name, m, EW, False) for name, m in MANDEL_METHODS]
        if args.perturb:
            runs += [(name, m, EW * (1 + PERTURBATION), True) for name, m in MANDEL_METHODS if name in PERTURBED]
        for name, (kind, settings), ew, perturbed in runs:
            method = (kind, dict(settings, **args.engineExtra) if kind == MSFLOW else settings)
            r = mandel_scene.run(method, elastic, ew, steps=steps, readings=readings, damping=damping)
            e = accuracy.mandel_errors(r["history"], r["nu"], r["nuU"])
            rows.append(dict(method=name, damping=damping, chosen=r["chosen"], failed=r["error"], errors=e,
                             error=abs(e["ratio"] - e["exact_ratio"]), history=r["history"], nu=r["nu"],
                             nuU=r["nuU"], B=r["B"], permeability=r["permeability"],
                             ns=r["running"] / (balls * steps) * 1e9, perturbed=perturbed))
            say(f"  damping {damping:g}, {name}{' (Ew x (1 + 1e-6))' if perturbed else ''}: {r['chosen']}; peak "
                f"{e['ratio']:.3f} p0 at T {e['time']:.3f} (Mandel {e['exact_ratio']:.3f} at {e['exact_time']:.3f}), "
                f"over the early value {e['ratio_early']:.3f}, curve error {e['curve']:.3f}, {rows[-1]['ns']:.0f} ns "
                "per ball-step" + (f"; stopped: {r['error']}" if r["error"] else ""))
    return dict(balls=balls, halfWidth=half, elastic=list(elastic), steps=steps, dry_ns=dry, rows=rows)


CASES = {"skempton": skempton_case, "terzaghi": terzaghi_case, "seepage": seepage_case, "sweep": sweep_case,
         "mandel": mandel_case, "ensemble": ensemble_case}
