"""The suite's ensemble case: the comparison's undrained box shear (loose and dense, to 10 %) run as replicas
that differ only by 1e-9 m moves of the balls, for each method, so that methods are told apart against the
spread that chaos alone makes (issue 15, part 2; the statistics are :mod:`msflow.ensemble`).

Each run is a YADE process of its own, ``scripts/compare_flowengine.py``'s worker (its Driver runs them, *jobs*
at a time, and keeps each run's job, log and result under ``OUT/ensemble-work``), started from the box specimen
that the sweep case also uses (``box-<state>-1.yade.gz`` in the cache).
"""
import os
import shutil

import compare_flowengine
from analytic.box_specimens import box_specimen
from comparison.lookup import AUTO, CV, DRY, coupled, flowengine

#: The ensemble's methods, by the suite's names.
METHODS = [("msflow auto", AUTO), ("msflow coupled every=1", coupled(1)), ("msflow coupled every=5", coupled(5)),
           ("FlowEngine default", flowengine("default")), ("FlowEngine finest", flowengine("finest")),
           ("constant volume", CV)]
#: Run once per state (replica 1): the cost every other method is set against.
DRY_METHOD = ("dry drained", DRY)
QUICK_METHODS = ("msflow auto", "FlowEngine default", "constant volume")
#: The largest move of a ball along each axis [m] that makes a replica (comparison_runs.jitter_positions).
JITTER = 1e-9
STRAIN, POINTS, TIMEOUT = 0.10, 50, 1500


def _tasks(states, replicas, boxes, methods, strain):
    """(job, timeout, name) of every run and (state, method name, replica) of each, the states in turn, and in each
    the replicas in turn, so that a run stopped early holds whole replicas of the first state."""
    tasks, owners = [], []
    for state in states:
        for replica in range(1, replicas + 1):
            for name, method in methods + ([DRY_METHOD] if replica == 1 else []):
                job = {"type": "shear", "specimen_path": boxes[state], "method": method, "strain": strain,
                       "points": POINTS, "stress_factor": None, "lateral_friction": 0.0, "jitter": JITTER,
                       "jitter_seed": replica}
                slug = "".join(c if c.isalnum() else "-" for c in name).lower()
                tasks.append((job, TIMEOUT, f"{state}-{replica}-{slug}"))
                owners.append((state, name, replica))
    return tasks, owners


def _row(state, name, replica, result, status, message, elapsed):
    out = result or {}
    rows = out.get("rows") or []
    chosen = (f"{out.get('chosen_mode', '-')}, every={out.get('chosen_every', '-')}" if out.get("method", {}).get("kind")
              == "msflow" else "-")
    return dict(method=name, state=state, replica=replica, status=out.get("status", status),
                message=out.get("message") or message, ns=out.get("ns_per_ball_step"), balls=out.get("balls"),
                chosen=chosen, lateral_error=out.get("lateral_error"), process_s=elapsed,
                confining=(out.get("settings") or {}).get("confining"),
                curve=[(r["axial_strain"], r["u"], r["p_eff"], r["q"]) for r in rows], perturbed=False)


def ensemble_case(args, say):
    """Every method on every state, *args.replicas* times; a run that fails is kept with its status."""
    quick = args.quick
    methods = [m for m in METHODS if not quick or m[0] in QUICK_METHODS]
    strain = 0.002 if quick else STRAIN
    states = args.states.split(",")[:1 if quick else None]
    replicas = min(args.replicas, 2) if quick else args.replicas
    boxes = {state: box_specimen(state, 1, args.cache) for state in states}
    tasks, owners = _tasks(states, replicas, boxes, methods, strain)
    say(f"ensemble: {len(states)} state(s) x {len(methods)} methods x {replicas} replicas (and a dry run per state) = "
        f"{len(tasks)} runs, "
        f"{args.jobs} at a time, to axial strain {strain:g}")
    driver = compare_flowengine.Driver(os.path.join(args.out, "ensemble-work"), shutil.which("yade") or "yade")
    rows = [_row(state, name, replica, res, st, msg, el)
            for (state, name, replica), (st, msg, res, el) in zip(owners, driver.run_all(tasks, args.jobs,
                                                                                         reuse=args.resume))]
    dry = {r["state"]: r["ns"] for r in rows if r["method"] == DRY_METHOD[0]}
    return dict(strain=strain, dry_ns_by_state=dry, jitter=JITTER, replicas=replicas, jobs=args.jobs, states=states,
                methods=[n for n, _ in methods], rows=rows)
