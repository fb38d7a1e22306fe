"""doc/accuracy.md's ensemble section: each method's replicas of the box shear, their mean path and spread, and
which methods the chaos lets one tell apart (:mod:`msflow.ensemble`). States, methods and dry costs are read
from the rows, so that runs split over processes (``--merge``) render as one."""
import math

import numpy as np

from msflow import ensemble

#: The references the distances are taken to: the finest setting of each engine.
REFERENCES = ("FlowEngine finest", "msflow coupled every=1")
DRY = "dry drained"


def _states(case):
    return list(dict.fromkeys(r["state"] for r in case["rows"]))


def _methods(case, state):
    return list(dict.fromkeys(r["method"] for r in case["rows"] if r["state"] == state and r["method"] != DRY))


def _stable(case, state, method):
    return [r for r in case["rows"] if r["state"] == state and r["method"] == method and r["status"] == "stable"
            and len(r["curve"]) > 1]


def ensembles(case, state):
    """{method: replica matrix} of *state*'s stable runs on one grid (to the smallest final strain), the grid, and
    the confining stress; methods with fewer than 2 stable runs are left out."""
    runs = {m: _stable(case, state, m) for m in _methods(case, state)}
    runs = {m: rs for m, rs in runs.items() if len(rs) >= 2}
    if not runs:
        return {}, None, None
    confining = next(iter(runs.values()))[0]["confining"]
    every = [r["curve"] for rs in runs.values() for r in rs]
    upto = min(max(p[0] for p in c) for c in every)
    out = {}
    grid = None
    for m, rs in runs.items():
        grid, out[m] = ensemble.replica_vectors([r["curve"] for r in rs], confining, upto)
    return out, grid, confining


def separations(matrices):
    """{(a, b): ensemble.separation} for every ordered pair of methods."""
    return {(a, b): ensemble.separation(matrices[a], matrices[b]) for a in matrices for b in matrices if a != b}


def _cost(case, state, method):
    ns = [r["ns"] for r in _stable(case, state, method) if r.get("ns")]
    return float(np.mean(ns)) if ns else math.nan


def _dry(case, state):
    return next((r["ns"] for r in case["rows"] if r["state"] == state and r["method"] == DRY and r.get("ns")),
                math.nan)


def _final(case, state, method, index):
    vals = [r["curve"][-1][index] / 1e3 for r in _stable(case, state, method)]
    return (float(np.mean(vals)), float(np.std(vals, ddof=1))) if len(vals) > 1 else (math.nan, math.nan)


def _to(seps, method, ref):
    s = seps.get((method, ref))
    if s is None:
        return "-" if method != ref else "(reference)"
    return f"{s['d']:.3f} (z {s['z']:.2f}, {ensemble.verdict(s['z'], s['chance_z'])})"


def _tiers(seps, methods, ref):
    """Methods within two pooled spreads of *ref*, and those beyond, each sorted by distance."""
    near = sorted((m for m in methods if m != ref and seps[(m, ref)]["z"] < ensemble.SIGNIFICANT),
                  key=lambda m: seps[(m, ref)]["d"])
    far = sorted((m for m in methods if m != ref and seps[(m, ref)]["z"] >= ensemble.SIGNIFICANT),
                 key=lambda m: seps[(m, ref)]["d"])
    # a ranking across the tiers holds only where the far method is also the further one
    near = [m for m in near if all(seps[(m, ref)]["d"] < seps[(f, ref)]["d"] for f in far)] if far else near
    return near, far


def _state_lines(case, state):
    matrices, grid, confining = ensembles(case, state)
    lines = [f"### {state}", ""]
    if not matrices:
        return lines + ["No method has two stable replicas.", ""]
    seps = separations(matrices)
    methods = list(matrices)
    balls = next(r["balls"] for r in case["rows"] if r["state"] == state and r.get("balls"))
    dry = _dry(case, state)
    lines += [f"{balls} balls, confining {confining / 1e3:g} kPa; paths compared up to axial strain "
              f"{grid[-1] * 100:.2f} % on {len(grid)} strains; distances d in units of the confining stress, "
              f"z = d over the pooled replica spread (chance level {ensemble.SIGNIFICANT:g} x sqrt(1/n_A + 1/n_B) "
              f"= {2 * seps[(methods[0], methods[1])]['chance_z']:.2f} for these n; distinguishable from z 2)."
              if len(methods) > 1 else "", "",
              "| method | stable runs / runs | auto chose | cost [ns/ball-step] (x dry) | final u [kPa], mean +- std | "
              "final p' [kPa], mean +- std | replica spread RMS(s) / sigma_3 | to " + " | to ".join(REFERENCES) + " |",
              "|---" * (7 + len(REFERENCES)) + "|"]
    for m in _methods(case, state):
        all_runs = [r for r in case["rows"] if r["state"] == state and r["method"] == m]
        stable = _stable(case, state, m)
        chosen = ", ".join(sorted({r["chosen"] for r in stable if r["chosen"] != "-"})) or "-"
        cost = _cost(case, state, m)
        u, p = _final(case, state, m, 1), _final(case, state, m, 2)
        spread = ensemble.rms(matrices[m].std(axis=0, ddof=1)) if m in matrices else math.nan
        refs = " | ".join(_to(seps, m, ref) if m in matrices and ref in matrices else "-" for ref in REFERENCES)
        lines.append(f"| {m} | {len(stable)} / {len(all_runs)} | {chosen} | {cost:.0f} ({cost / dry:.2f}) | "
                     f"{u[0]:.1f} +- {u[1]:.1f} | {p[0]:.1f} +- {p[1]:.1f} | {spread:.3f} | {refs} |")
    failed = [r for r in case["rows"] if r["state"] == state and r["status"] != "stable" and r["method"] != DRY]
    if failed:
        lines += ["", "Runs that did not end stable: " + "; ".join(
            f"{r['method']} replica {r['replica']}: {r['status']} ({r['message'][:100]})" for r in failed) + "."]
    lines += ["", "z between every two methods (row against column):", "",
              "| | " + " | ".join(methods) + " |", "|---" * (len(methods) + 1) + "|"]
    for a in methods:
        lines.append(f"| {a} | " + " | ".join("-" if a == b else f"{seps[(a, b)]['z']:.2f}" for b in methods) + " |")
    lines += [""] + _statements(seps, methods) + [""]
    return lines


def _statements(seps, methods):
    pairs = [(a, b) for i, a in enumerate(methods) for b in methods[i + 1:]]
    by = {v: [] for v in ("distinguishable", "means differ", "indistinguishable")}
    for a, b in pairs:
        s = seps[(a, b)]
        by[ensemble.verdict(s["z"], s["chance_z"])].append(f"{a} / {b} ({s['z']:.2f})")
    out = [f"- Distinguishable (z >= 2): {'; '.join(by['distinguishable']) or 'none'}.",
           f"- Means differ beyond twice their standard error, but replicas overlap: "
           f"{'; '.join(by['means differ']) or 'none'}.",
           f"- Not distinguishable: {'; '.join(by['indistinguishable']) or 'none'}."]
    for ref in REFERENCES:
        if ref not in methods:
            continue
        near, far = _tiers(seps, methods, ref)
        if near and far:
            out.append(f"- Ranking against {ref}, significant at two pooled spreads: {', '.join(near)} "
                       f"{'is' if len(near) == 1 else 'are'} nearer to it than {', '.join(far)} (within a group no "
                       "ranking is stated).")
        else:
            out.append(f"- Against {ref} no ranking is significant: "
                       + ("every method is within two pooled spreads of it." if near else
                          "every method is beyond two pooled spreads of it, and the distances between them are "
                          "not tested." if far else "no other method."))
    return out


def section(case, figure):
    rows = case["rows"]
    runs = [r for r in rows if r["method"] != DRY]
    seconds = sum(r.get("process_s") or 0 for r in rows)
    untimed = sum(1 for r in rows if r.get("process_s") is None)
    replicas = max(r["replica"] for r in rows)
    lines = ["## Shear ensembles (part 2)", "",
             f"The comparison's undrained box shear (`scripts/compare_flowengine.py`'s worker: closed cell, side walls "
             f"frictionless at 20 kPa total, top platen at 0.01 m/s) to {case['strain'] * 100:g} % axial strain, each "
             f"method run as {replicas} replicas that differ only by moving every ball by up to "
             f"{case['jitter']:g} m along each axis (seeds 1..{replicas}, `comparison_runs.jitter_positions`), from the "
             "box specimens of the sweep. Each replica's path, u and p' over the confining stress on one grid of "
             "strains, is one vector; a method's mean path and spread are over its replicas, and two methods' "
             "distance d is the RMS of the difference of their mean paths (the comparison's d for single runs), "
             "z that distance in pooled replica standard deviations (`msflow.ensemble`). A ranking is stated only "
             "where it holds at two pooled spreads. The runs' processes took "
             f"{seconds / 60:.0f} min, {case.get('jobs', 2)} at a time ({len(runs)} shear runs and a dry one "
             "per state, whose cost the x dry column divides by"
             + (f"; {untimed} runs kept from an earlier, stopped run that recorded no process time" if untimed else "")
             + ").", ""]
    for state in _states(case):
        lines += _state_lines(case, state)
    lines += [f"![Mean paths and replica spreads]({figure})"]
    return lines


def figure(case, path):
    """Each state's mean u and p' paths with a band of one replica standard deviation, per method."""
    from analytic.report import _pyplot, _save
    plt = _pyplot()
    states = _states(case)
    fig, axes = plt.subplots(len(states), 2, figsize=(11, 4 * len(states)), squeeze=False)
    for row, state in zip(axes, states):
        matrices, grid, confining = ensembles(case, state)
        for k, (m, x) in enumerate(matrices.items()):
            g = len(grid)
            for ax, part, name in ((row[0], x[:, :g], "u"), (row[1], x[:, g:], "p'")):
                mean, std = part.mean(axis=0), part.std(axis=0, ddof=1)
                ax.plot(grid * 100, mean, color=f"C{k}", lw=1.2, label=f"{m} ({len(x)})")
                ax.fill_between(grid * 100, mean - std, mean + std, color=f"C{k}", alpha=0.15, lw=0)
                ax.set_ylabel(f"{name} / sigma_3")
        for ax in row:
            ax.set_xlabel("axial strain [%]")
            ax.set_title(f"{state}: mean of the replicas +- one standard deviation", fontsize=9)
            ax.grid(alpha=0.3)
        row[0].legend(fontsize=7)
    _save(plt, fig, path)


def chart_panels(case, reference=REFERENCES[0]):
    """(title, what, points) of each state for the error-cost chart: each method's mean cost, its d to
    *reference*'s mean path and the standard error of that d (spread x chance_z) as its bar."""
    panels = []
    for state in _states(case):
        matrices, _, _ = ensembles(case, state)
        if reference not in matrices:
            continue
        points = []
        for m, x in matrices.items():
            if m == reference:
                continue
            s = ensemble.separation(x, matrices[reference])
            points.append((m, "", _cost(case, state, m), s["d"], False, s["spread"] * s["chance_z"]))
        panels.append((f"shear, {state} (ensembles)", f"d to {reference}'s mean path / sigma_3", points))
    return panels
