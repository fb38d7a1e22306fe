"""Problems with an exact answer, run with msflow and with YADE's FlowEngine on the same packings (issue 15):
doc/accuracy.md and its figures.

    yade -n -x scripts/analytic_suite.py [--cases skempton,terzaghi,seepage,sweep,mandel,ensemble] [--perturb] [--quick]
    yade -n -x scripts/analytic_suite.py --report-only [--merge DIR,...]   (the document from the results)

Cases (each writes its rows to results/accuracy/results.json as it goes; --report-only renders them):

* skempton: the dense box (``specimen.prepare('box', 'dense', seed=1)``), rattlers held, a 2 kPa isotropic step
  on the plain TriaxialStressController for 30,000 steps, undrained. B of each method against its own formula
  (:mod:`msflow.skempton`), K_skel from the same step dry.
* terzaghi: the column of :mod:`msflow.oedometer_scene` (1,000 balls at 10 kPa), a 1 kPa step on its drained,
  stress-controlled top wall, Ew = each multiplier times the column's measured constrained modulus M, at each
  NewtonIntegrator damping, to T_v = 2 in 40,000 steps (:mod:`msflow.consolidation` for msflow, on its
  fluid-aware servo; :mod:`msflow.flowengine_consolidation` for FlowEngine, on the plain controller, its
  conductivity measured by a permeameter run). Errors of :func:`msflow.accuracy.terzaghi_errors`.
* seepage: the same column, its balls and top wall moved at an imposed uniform compression rate, drained at the
  top: the fluid alone against the exact mean pressure (:mod:`msflow.seepage`), the skeleton taken out.
* sweep: the loose box (``specimen.prepare('box', 'loose', seed=1)``) sheared to 2 % with its platens drained, at
  permeabilities 1e-7 to 1e-2 m/s: the final pore pressure must fall monotonically from the closed cell's to 0
  (:func:`msflow.accuracy.drainage_sweep`); msflow coupled every=1 and auto (its choice printed).
* ensemble: the comparison's undrained box shear, loose and dense, to 10 %, each method run as --replicas
  replicas that differ only by 1e-9 m moves of the balls, --jobs YADE processes at a time (the loose half: 39 minutes
  for 8 replicas on 2 cores): mean paths, replica spreads, and which methods differ beyond two pooled spreads
  (:mod:`msflow.ensemble`, ``scripts/analytic/ensemble_case.py``).
* mandel: the column as Mandel's plane-strain specimen (:mod:`msflow.mandel_scene`), x walls drained at the
  confining stress, a 1 kPa step on the top wall, at each NewtonIntegrator damping: the centre's overshoot and its
  time against Mandel's (:func:`msflow.accuracy.mandel_errors`), nu and G from a dry step.

The document ends with one chart of every case's error against its cost (doc/figures/accuracy_vs_cost.png).

Methods: msflow ``auto`` (what it picks is printed), coupled ``every=1`` and ``every=5`` (Skempton also
``lumped`` and ``undrained``); FlowEngine's 'default' and 'finest' presets (msflow.comparison_methods). The
cost of each is its wall time per ball and DEM step, beside the dry run's of the same scene.

--perturb runs msflow coupled every=1 and FlowEngine default again at Ew x (1 + 1e-6): the cases are not
chaotic, so each error moves by a small share of itself (printed; the suite's check is 1 %). --quick runs a few
hundred steps of each case (terzaghi: the first Ew and damping only), as a smoke test
(tests/yade/test_analytic_suite.py); its figures mean nothing.
"""
import argparse
import json
import os
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath((lambda: None).__code__.co_filename)))
sys.path.insert(0, os.path.join(REPO, "scripts"))

from analytic import report  # noqa: E402  (the scripts' own package, after the path is set)
from msflow import engine_attributes  # noqa: E402

PERTURBATION = 1e-6


def arguments(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", default="skempton,terzaghi,seepage,sweep,mandel,ensemble",
                   help="comma-separated: skempton, terzaghi, seepage, sweep, mandel, ensemble")
    p.add_argument("--multipliers", default="paper,100",
                   help="terzaghi: Ew over the column's constrained modulus M ('paper': the paper's Ew)")
    p.add_argument("--dampings", default="0,0.2", help="terzaghi, mandel: NewtonIntegrator damping")
    p.add_argument("--cache", default=os.path.join(REPO, "results", "consolidation"),
                   help="terzaghi, seepage, sweep, mandel: folder keeping the built column (consolidation_check.py's by "
                        "default) and the sweep's box")
    p.add_argument("--slowdown", type=float, default=1.0,
                   help="terzaghi: run the consolidation this many times slower (T_v 1 after 20,000 x F steps): "
                        "the load step's wave then dies out earlier in T_v")
    p.add_argument("--replicas", type=int, default=8, help="ensemble: replicas of each method and state")
    p.add_argument("--states", default="loose,dense", help="ensemble: the box specimens sheared")
    p.add_argument("--jobs", type=int, default=2, help="ensemble: YADE processes at a time")
    p.add_argument("--resume", action="store_true", help="ensemble: keep the runs an earlier, stopped run of the same "
                                                         "states and replicas left in OUT/ensemble-work")
    p.add_argument("--perturb", action="store_true", help="also Ew x (1 + 1e-6), the round-off check")
    p.add_argument("--engine", action="append", default=[], metavar="NAME=VALUE",
                   help="terzaghi, mandel: another attribute of every msflow engine (--engine drainedGap=True)")
    p.add_argument("--quick", action="store_true", help="a smoke test: few steps, figures meaningless")
    p.add_argument("--out", default=os.path.join(REPO, "results", "accuracy"), help="results folder")
    p.add_argument("--doc", default=None, help="the document (default doc/accuracy.md; with --quick none)")
    p.add_argument("--figures", default=None, help="folder of the figures (default doc/figures; with --quick OUT)")
    p.add_argument("--report-only", action="store_true", help="render the document from OUT/results.json")
    p.add_argument("--merge", default="", help="with --report-only: more results folders whose cases and rows "
                                               "join OUT's (runs split over processes, e.g. by --dampings)")
    args = p.parse_args(argv)
    args.engineExtra = engine_attributes.fromOptions(args.engine, p)
    return args


def merged(paths):
    """The results of several runs as one: their headers and wall times listed, a case's rows joined."""
    results = None
    for p in paths:
        with open(p) as f:
            r = json.load(f)
        for case in r["cases"].values():
            for row in case["rows"]:  # each row against the dry run of its own process
                if "dry_ns" in case:
                    row.setdefault("dry_ns", case["dry_ns"])
        if results is None:
            results = r
            continue
        results["headers"] += r["headers"]
        results["seconds"] += r["seconds"]
        for name, case in r["cases"].items():
            if name in results["cases"]:
                results["cases"][name]["rows"] += case["rows"]
            else:
                results["cases"][name] = case
    return results


def main(argv):
    args = arguments(argv)
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "results.json")
    doc = args.doc or (None if args.quick else os.path.join(REPO, "doc", "accuracy.md"))
    figures = args.figures or (args.out if args.quick else os.path.join(REPO, "doc", "figures"))
    if args.report_only:
        results = merged([path] + [os.path.join(d, "results.json") for d in args.merge.split(",") if d])
        results["rendered"] = " ".join(["yade", "-n", "-x", "scripts/analytic_suite.py"] + list(argv))
    else:
        from analytic import cases
        from msflow import provenance
        command = ["yade", "-n", "-x", "scripts/analytic_suite.py"] + list(argv)
        results = {"headers": [provenance.header(REPO, command)], "quick": args.quick, "cases": {}}
        clock = time.time()
        for case in args.cases.split(","):
            if case not in cases.CASES:
                sys.exit(f"analytic_suite: unknown case {case!r} (known: {', '.join(cases.CASES)})")
            results["cases"][case] = cases.CASES[case](args, lambda line: print(line, flush=True))
            with open(path, "w") as f:
                json.dump(results, f, indent=1)
        results["seconds"] = [time.time() - clock]
        with open(path, "w") as f:
            json.dump(results, f, indent=1)
        with open(path) as f:
            results = json.load(f)  # the report reads what --report-only reads
    report.write(results, doc, figures)
    print(f"analytic_suite: results in {path}" + (f", document {doc}" if doc else ""), flush=True)


main(sys.argv[1:])
sys.exit(0)
