"""doc/accuracy.md and its figures from the suite's results (scripts/analytic_suite.py), one function per
section."""
import math
import os

import numpy as np

from msflow import accuracy, mandel, seepage, terzaghi

from analytic import ensemble_report

#: Issue 15's targets for msflow on Terzaghi's case: U within 0.05 (from the mean pressure), the bottom's
#: pressure within 0.05 of the step at T_v 0.2, 0.5, 1, the mean never rising by 2 % of the step, t50 within 10 %.
TARGETS = dict(U_mean=0.05, bottom_error=0.05, oscillation=0.02, t50=0.10)
SKEMPTON_TARGET = 0.05
#: Mandel-Cryer: the overshoot present (peak above 1.05 p0) and its time within a factor 1.5 of Mandel's.
MANDEL_OVERSHOOT, MANDEL_TIME_FACTOR = 1.05, 1.5


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(plt, fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _why(message):
    """A run's stop message on one line: the engine's own, where YADE wrapped it as a PyRunner's error (the
    command, the message after 'ERROR:', a stack trace) because it was raised in another engine's PyRunner."""
    text = str(message)
    if "ERROR:" in text:
        text = text.split("ERROR:", 1)[1].split("STACK TRACE:", 1)[0]
    return " ".join(text.split())


def _f(x, fmt="{:.3f}"):
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else fmt.format(x)


def _modulus_label(row, case):
    return "the paper's Ew" if row["multiplier"] == "paper" else f"{row['multiplier']} x M"


def _roundoff(rows, key, what):
    """Lines for each perturbed row: how far its error moved, over itself."""
    lines = []
    for p in (r for r in rows if r.get("perturbed")):
        base = next((r for r in rows if not r.get("perturbed") and r["method"] == p["method"]
                     and all(r.get(k) == p.get(k) for k in key)), None)
        if base:
            share = accuracy.roundoff_share(base["error"], p["error"])
            where = ", ".join(f"{k} {p[k]}" for k in key)
            if math.isnan(share):
                lines.append(f"* {p['method']}{' (' + where + ')' if where else ''}: no {what} to compare (the run "
                             "stopped)")
                continue
            lines.append(f"* {p['method']}{' (' + where + ')' if where else ''}: {what} {base['error']:.4g}, at Ew x "
                         f"(1 + 1e-6) {p['error']:.4g}: moved by {_f(100 * share, '{:.3g}')} % of itself "
                         f"({'below' if share < 0.01 else 'above'} 1 %)")
    return lines


def skempton_section(case):
    lines = ["## Skempton's B", "",
             f"The dense box (`specimen.prepare('box', 'dense', seed=1)`, {case['balls']} balls), rattlers held, a "
             f"{case['dsig']:g} Pa isotropic step on the plain TriaxialStressController, {case['steps']:,} steps, "
             f"closed. K_skel = {case['K_skel']:.4g} Pa from the same step dry ({case['dry_ns']:.0f} ns per "
             "ball-step). "
             "Each method against its own formula: msflow (paper law) 1 / (1 + K_skel / Ew), FlowEngine "
             "1 / (1 + n K_skel / K_f) with its K_f = Ew n (`msflow.comparison_methods`).", "",
             "| method | what it ran | B | its formula | error: abs(B / formula - 1) | ns per ball-step | x dry |",
             "|---|---|---|---|---|---|---|"]
    for r in (r for r in case["rows"] if not r["perturbed"]):
        lines.append(f"| {r['method']} | {r['chosen'] or '-'} | {r['B']:.5f} | {r['formula']:.5f} | {r['error']:.2e} "
                     f"| {r['ns']:.0f} | {r['ns'] / case['dry_ns']:.2f} |")
    met = [r["method"] for r in case["rows"] if not r["perturbed"] and r["method"].startswith("msflow")
           and r["error"] <= SKEMPTON_TARGET]
    msflow = [r for r in case["rows"] if not r["perturbed"] and r["method"].startswith("msflow")]
    lines += ["", f"Target (msflow within {SKEMPTON_TARGET:.0%} of its formula): met by {len(met)} of {len(msflow)} "
              "msflow settings."]
    roundoff = _roundoff(case["rows"], (), "error")
    if roundoff:
        lines += ["", "Round-off check:", ""] + roundoff
    return lines


def _with_errors(case):
    """The case's rows with their errors computed from their records (msflow.accuracy as it is now)."""
    rows = []
    for r in case["rows"]:
        e = accuracy.terzaghi_errors(r["history"], 1e3, case["M"], r["stiffness"], r["h0"])
        e["bottom"] = {f"{c:g}": v for c, v in e["bottom"].items()}
        rows.append(dict(r, errors=e, error=e["U_mean"]))
    return rows


def terzaghi_section(case, figure):
    case = dict(case, rows=_with_errors(case))
    lines = ["## Terzaghi's consolidation", "",
             f"The column of `msflow.oedometer_scene` ({case['balls']} balls, porosity {case['porosity']:.3f}, "
             f"constrained modulus M = {case['M']:.4g} Pa measured by a dry 1 kPa step), a 1 kPa step on its top "
             f"wall, which is drained and stress-controlled; the other walls held and closed; porosity law "
             f"(M_f = Ew / n), to T_v = {case['timeFactor']:g} in 20,000 x {case['timeFactor']:g} x the row's "
             f"slowdown steps (dry: {case['dry_ns']:.0f} ns per ball-step). "
             "c_v = k / (rho_w g (1/M + 1/M_f)) with M measured and k each engine's own: msflow's input "
             "permeability (its network reproduces it, doc/method.md section 4), FlowEngine's measured by a "
             "permeameter run on the column (its permeabilityFactor scaled so that the measured k is the run's). "
             "msflow runs on its fluid-aware servo, FlowEngine on the plain controller (it adds its forces before "
             "the controller runs). FlowEngine runs with the O.dt msflow chose for the same Ew.", "",
             "Errors (`msflow.accuracy.terzaghi_errors`): the largest abs(U - U_Terzaghi) over T_v 0.05-1 from the "
             "mean excess pressure and from the settlement; the bottom tenth's pressure over the step at T_v 0.2 / "
             "0.5 / 1 (Terzaghi's in brackets) and its largest distance; t50 over Terzaghi's 0.197; the largest rise "
             "of the mean pressure over the step.", "",
             "| Ew | damping | slowdown | method | what it ran | U from the mean | U from the settlement "
             "| bottom u / step at "
             "T_v 0.2 / 0.5 / 1 (Terzaghi) | t50 / Terzaghi's | rise of the mean | ns per ball-step | x dry | "
             "msflow targets |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in (r for r in case["rows"] if not r.get("perturbed")):
        e = r["errors"]
        bottom = " / ".join(f"{e['bottom'][c][0]:.2f}" if c in e["bottom"] else "-" for c in ("0.2", "0.5", "1"))
        exact = " / ".join(f"{e['bottom'][c][1]:.2f}" if c in e["bottom"] else "-" for c in ("0.2", "0.5", "1"))
        verdict = "-"
        if r["method"].startswith("msflow"):
            misses = [k for k, v in TARGETS.items()
                      if not (abs(e[k] - 1) <= v if k == "t50" else e[k] <= v)]
            verdict = "met" if not misses else "missed: " + ", ".join(misses)
        ran = f"{r['same_as']}'s run (it chose {r['chosen']})" if r.get("same_as") else r["chosen"]
        stopped = f"; stopped: {_why(r['failed'])}" if r.get("failed") else ""
        lines.append(f"| {_modulus_label(r, case)} | {r['damping']:g} | {r.get('slowdown', 1):g} | {r['method']} "
                     f"| {ran}{stopped} "
                     f"| {_f(e['U_mean'])} | {_f(e['U_settlement'])} | {bottom} ({exact}) | {_f(e['t50'])} "
                     f"| {_f(e['oscillation'])} | {r['ns']:.0f} | {r['ns'] / case['dry_ns']:.2f} | {verdict} |")
    fe = [r for r in case["rows"] if r["method"].startswith("FlowEngine") and not r.get("perturbed")]
    if fe:
        ks = sorted({round(r["conductivity"], 9) for r in fe})
        lines += ["", f"FlowEngine's permeameter on the column: k = {' to '.join(f'{k:.4g}' for k in (ks[0], ks[-1]))} "
                  "m/s at -permeabilityFactor x rho_w g = 1e-3 m/s (its presets alike); each run's factor is scaled "
                  "by the ratio."]
    roundoff = _roundoff(case["rows"], ("multiplier", "damping"), "U error from the mean")
    if roundoff:
        lines += ["", "Round-off check:", ""] + roundoff
    lines += ["", f"![Terzaghi's case]({figure})"]
    return lines


def terzaghi_figure(case, path):
    plt = _pyplot()
    groups = sorted({(r["damping"], r["multiplier"], r.get("slowdown", 1)) for r in case["rows"]},
                    key=lambda g: (g[2], g[0], str(g[1])))
    fig, axes = plt.subplots(2, len(groups), figsize=(4 * len(groups), 7), squeeze=False)
    T = np.linspace(0.005, 2, 400)
    for col, (damping, word, slowdown) in enumerate(groups):
        top, bottom = axes[0][col], axes[1][col]
        top.plot(T, [1 - terzaghi.meanPressure(t) for t in T], "k-", lw=2, label="Terzaghi")
        for r in case["rows"]:
            if ((r["damping"], r["multiplier"], r.get("slowdown", 1)) != (damping, word, slowdown) or r.get("perturbed")
                    or r.get("same_as")):
                continue
            h = np.array(r["history"], dtype=float)
            if not len(h):
                continue
            u0 = terzaghi.initialRatio(case["M"], r["fluidModulus"] / case["porosity"]) * 1e3
            top.plot(h[:, 0], 1 - h[:, 2] / u0, lw=1, label=r["method"])
            bottom.plot(h[:, 0], h[:, 1] / 1e3, lw=1, label=r["method"])
        u0 = terzaghi.initialRatio(case["M"], next(r["fluidModulus"] for r in case["rows"]
                                                   if r["multiplier"] == word) / case["porosity"])
        bottom.plot(T, [terzaghi.slabPressure(0.9, 1.0, t) * u0 for t in T], "k-", lw=2, label="Terzaghi")
        label = "paper's Ew" if word == "paper" else f"Ew = {word} M"
        top.set_title(f"{label}, damping {damping:g}" + (f", {slowdown:g} x slower" if slowdown != 1 else ""),
                      fontsize=9)
        top.set_ylabel("U from the mean pressure")
        bottom.set_ylabel("bottom tenth's u / step")
        for ax in (top, bottom):
            ax.set_xscale("log")
            ax.set_xlim(0.005, 2)
            ax.set_xlabel("T_v")
            ax.grid(alpha=0.3)
        top.set_ylim(-0.5, 1.5)
        bottom.set_ylim(-0.5, 1.5)
    axes[0][0].legend(fontsize=7)
    _save(plt, fig, path)


def seepage_section(case, figure):
    lines = ["## Seepage under an imposed compression: the fluid alone", "",
             f"The same column ({case['balls']} balls, porosity {case['porosity']:.3f}), every ball and the top wall "
             "moved affinely towards the fixed bottom at a constant strain rate (velocities imposed: no force moves "
             f"them), to a strain of 1e-4 in {case['steps']:,} steps; the top wall drained, the other walls closed; "
             "the paper's Ew, porosity law. The skeleton is out of the problem: the exact mean pressure over its "
             "steady value u_s = r rho_w g H^2 / (3 k) is 1 - 6 sum exp(-M_j^2 T) / M_j^4 with T = k M_f t / "
             "(rho_w g H^2) (`msflow.seepage`), the permeability set so that T reaches 2 at the end. msflow's k is "
             "its input; FlowEngine's is scaled from its permeameter on the column, as in Terzaghi's case. Errors: "
             "the largest distance of mean(u) / u_s from the exact curve over T 0.1-2, and the steady mean's "
             "relative error at the end.", "",
             "| method | what it ran | transient error | steady mean error | ns per ball-step |",
             "|---|---|---|---|---|"]
    for r in (r for r in case["rows"] if not r["perturbed"]):
        lines.append(f"| {r['method']} | {r['chosen']} | {r['error']:.4f} | {r['steady']:+.4f} | {r['ns']:.0f} |")
    lines += ["", "The ball motion is imposed, so the cost is the fluid's and the integrator's only, not a DEM "
              "run's: it is not set beside a dry run."]
    roundoff = _roundoff(case["rows"], (), "transient error")
    if roundoff:
        lines += ["", "Round-off check:", ""] + roundoff
    lines += ["", f"![The seepage case]({figure})"]
    return lines


def seepage_figure(case, path):
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    T = np.linspace(0.005, 2.2, 300)
    ax.plot(T, [seepage.meanRatio(t) for t in T], "k-", lw=2, label="exact")
    for r in (r for r in case["rows"] if not r["perturbed"]):
        h = np.array(r["history"], dtype=float)
        ax.plot(h[:, 0], h[:, 1], lw=1, label=r["method"])
    ax.set_xlabel("T = k M_f t / (rho_w g H^2)")
    ax.set_ylabel("mean u / steady mean")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    _save(plt, fig, path)


def mandel_section(case, figure):
    nu, e, g, k = case["elastic"]
    rows = [r for r in case["rows"] if not r["perturbed"]]
    nuU = rows[0]["nuU"] if rows else float("nan")
    lines = ["## Mandel-Cryer", "",
             f"The same column as Mandel's specimen (`msflow.mandel_scene`, half-width a = {case['halfWidth']:.4f} m): "
             "its x walls keep the confining stress and are drained, the z walls are held (plane strain) and closed, "
             "the bottom is held and the top wall takes a 1 kPa step; the walls are frictionless. The skeleton, "
             f"from a dry plane-strain step: nu = {nu:.3f}, E = {e:.3g} Pa, G = {g:.3g} Pa, K = {k:.3g} Pa; with the "
             f"paper's Ew (porosity law) nu_u = {nuU:.3f} and B = {rows[0]['B']:.3f}. The permeability makes T = c t "
             f"/ a^2 reach 0.5 in {case['steps']:,} steps, c Mandel's coefficient (`msflow.mandel`); FlowEngine's "
             "from its permeameter, as above (measured along the column, used across it). msflow on its "
             "fluid-aware servo, FlowEngine on the plain controller. The centre: the balls (msflow) or points "
             "(FlowEngine) within a tenth of the width of the middle plane. Errors (`msflow.accuracy.mandel_errors`): "
             "the centre's peak over Mandel's p0 = B (1 + nu_u) / 3 x step from T = 0.005 on (the load step's wave "
             "passed) and the T of it; the same peak over the centre's pressure at T = 0.005 (the measured start); "
             "the largest distance from Mandel's curve over T 0.01-1.", "",
             "| damping | method | what it ran | peak / p0 (Mandel's) | at T (Mandel's) | peak / early value | "
             "curve error | ns per ball-step | x dry | msflow targets |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        er = r["errors"]
        verdict = "-"
        if r["method"].startswith("msflow"):
            ok = (er["ratio"] > MANDEL_OVERSHOOT and er["exact_time"] / MANDEL_TIME_FACTOR <= er["time"]
                  <= er["exact_time"] * MANDEL_TIME_FACTOR) if not r["failed"] else False
            verdict = "met" if ok else "missed"
        stopped = f"; stopped: {_why(r['failed'])}" if r["failed"] else ""
        cost = f"{r['ns']:.0f} | {r['ns'] / case['dry_ns']:.2f}" if r["history"] else "- | -"
        lines.append(f"| {r['damping']:g} | {r['method']} | {r['chosen']}{stopped} | {_f(er['ratio'])} "
                     f"({er['exact_ratio']:.3f}) | {_f(er['time'])} ({er['exact_time']:.3f}) | {_f(er['ratio_early'])} "
                     f"| {_f(er['curve'])} | {cost} | {verdict} |")
    roundoff = _roundoff(case["rows"], ("damping",), "overshoot error")
    if roundoff:
        lines += ["", "Round-off check:", ""] + roundoff
    lines += ["", f"![Mandel-Cryer]({figure})"]
    return lines


def mandel_figure(case, path):
    plt = _pyplot()
    dampings = sorted({r["damping"] for r in case["rows"]})
    fig, axes = plt.subplots(1, len(dampings), figsize=(5 * len(dampings), 4), squeeze=False)
    for ax, damping in zip(axes[0], dampings):
        rows = [r for r in case["rows"] if r["damping"] == damping and not r["perturbed"]]
        T = np.linspace(0.002, 0.6, 300)
        ax.plot(T, [mandel.centreRatio(t, rows[0]["nu"], rows[0]["nuU"], terms=80) for t in T], "k-", lw=2,
                label="Mandel")
        for r in rows:
            h = np.array(r["history"], dtype=float)
            if len(h):
                ax.plot(h[:, 0], h[:, 1], lw=1, label=r["method"])
        ax.set_xscale("log")
        ax.set_ylim(-0.2, 2.0)
        ax.set_xlabel("T = c t / a^2")
        ax.set_ylabel("centre pressure / p0")
        ax.set_title(f"damping {damping:g}", fontsize=9)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    _save(plt, fig, path)


#: How far the sweep's u / u_undrained may rise from one permeability to the next and still count as falling:
#: none (the issue asks for a monotonic fall; a rise inside the shear's chaos is reported as one).
SWEEP_TOLERANCE = 0.0


def _sweep_measures(case, method):
    rows = [r for r in case["rows"] if r["method"] == method]
    undrained = next(r["u"] for r in case["rows"] if r["method"] == "undrained reference")
    return rows, accuracy.drainage_sweep([r["permeability"] for r in rows], [r["u"] for r in rows], undrained,
                                         SWEEP_TOLERANCE)


def sweep_section(case, figure):
    ref = next(r for r in case["rows"] if r["method"] == "undrained reference")
    dry = next(r for r in case["rows"] if r["method"] == "dry")
    lines = ["## Drainage sweep", "",
             f"The loose box (`specimen.prepare('box', 'loose', seed=1)`, {case['balls']} balls) sheared at 0.01 "
             f"m/s to {100 * case['strain']:g} % axial strain (`msflow.comparison_runs.shear`), its two platens "
             "drained, "
             "at permeabilities over five decades, with msflow coupled every=1 and auto; the closed cell (coupled "
             f"every=1) is the undrained end: u = {ref['u']:.0f} Pa, p' = {ref['p_eff']:.0f} Pa; the dry run is the "
             f"drained end: u = 0, p' = {dry['p_eff']:.0f} Pa. The pore pressure at the end over the undrained one "
             "must fall monotonically with the permeability, from 1 to 0. auto's choice, and the drainage number "
             "it chose by, stand beside each answer.", "",
             "| k [m/s] | coupled every=1: u [Pa] | u / undrained | p' [Pa] | auto: chose | drainage number | "
             "u [Pa] | u / undrained | ns per ball-step, coupled / auto |",
             "|---|---|---|---|---|---|---|---|---|"]
    coupled, ec = _sweep_measures(case, "msflow coupled every=1")
    auto, ea = _sweep_measures(case, "msflow auto")
    for c in sorted(coupled, key=lambda r: r["permeability"]):
        a = next((r for r in auto if r["permeability"] == c["permeability"]), None)
        lines.append(f"| {c['permeability']:g} | {c['u']:.0f} | {c['u'] / ref['u']:.3f} | {c['p_eff']:.0f} | "
                     + (f"{a['chosen']} | {_f(a['drainage'], '{:.3g}')} | {a['u']:.0f} | {a['u'] / ref['u']:.3f} | "
                        f"{c['ns']:.0f} / {a['ns']:.0f} |" if a else "- | - | - | - | - |"))
    for name, e in (("coupled every=1", ec), ("auto", ea)):
        lines.append("")
        lines.append(f"{name}: u / undrained from {e['ratios'][0]:.3f} to {e['ratios'][-1]:.3f}, "
                     + ("falling monotonically" if e["monotonic"] else "**not monotonic**")
                     + f"; the least permeable end is {e['undrained_end']:.3f} from the undrained answer, the most "
                     f"permeable {e['drained_end']:.3f} from the drained one.")
    stopped = [r for r in case["rows"] if r["status"] != "stable"]
    if stopped:
        lines += ["", "Stopped: " + "; ".join(f"{r['method']} at k {r['permeability']}: {r['message']}"
                                            for r in stopped)]
    lines += ["", f"![The drainage sweep]({figure})"]
    return lines


def sweep_figure(case, path):
    plt = _pyplot()
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    for method, marker in (("msflow coupled every=1", "o-"), ("msflow auto", "s--")):
        rows, e = _sweep_measures(case, method)
        ks = sorted(r["permeability"] for r in rows)
        left.plot(ks, e["ratios"], marker, label=method)
    left.axhline(1, color="k", lw=0.8)
    left.axhline(0, color="k", lw=0.8)
    left.set_xscale("log")
    left.set_xlabel("permeability k [m/s]")
    left.set_ylabel(f"u / undrained u at {100 * case['strain']:g} % axial strain")
    left.grid(alpha=0.3)
    left.legend(fontsize=8)
    for r in case["rows"]:
        if r["method"] in ("msflow coupled every=1", "undrained reference", "dry"):
            c = np.array(r["curve"], dtype=float)
            label = r["method"] if r["permeability"] is None else f"k {r['permeability']:g}"
            right.plot(c[:, 0], c[:, 1] / 1e3, "k-" if r["permeability"] is None else "-", lw=1, label=label)
    right.set_xlabel("axial strain")
    right.set_ylabel("u [kPa], coupled every=1")
    right.grid(alpha=0.3)
    right.legend(fontsize=7)
    _save(plt, fig, path)


def _chart_points(name, case):
    """(label, where, ns per ball-step, error, stopped, error bar) of each unperturbed row of a case."""
    points = []
    for r in case["rows"]:
        if r.get("perturbed") or r.get("same_as"):
            continue
        if name == "terzaghi":
            where = ("paper Ew" if r["multiplier"] == "paper" else f"{r['multiplier']} M") + f", d {r['damping']:g}" \
                + (f", x{r['slowdown']:g} slower" if r.get("slowdown", 1) != 1 else "")
            points.append((r["method"], where, r["ns"], r["errors"]["U_mean"], bool(r.get("failed")), None))
        elif name == "mandel":
            points.append((r["method"], f"d {r['damping']:g}", r["ns"], r["error"], bool(r["failed"]), None))
        else:
            points.append((r["method"], "", r["ns"], r["error"], False, None))
    return points


#: The chart's panels of the analytic cases: case, its error's name.
CHART = [("skempton", "abs(B / its formula - 1)"), ("terzaghi", "U error from the mean pressure"),
         ("seepage", "transient error of mean u / u_s"), ("mandel", "abs(peak - Mandel's peak) / p0")]


def _chart_panels(cases):
    """(title, error's name, points) of every panel: the analytic cases', then each shear ensemble's state."""
    panels = [(name, what, _chart_points(name, cases[name])) for name, what in CHART if name in cases]
    if "ensemble" in cases:
        panels += ensemble_report.chart_panels(cases["ensemble"])
    return panels


def chart(cases, path):
    """doc/figures/accuracy_vs_cost.png: each case's error against its cost, one marker per method and setting."""
    plt = _pyplot()
    panels = _chart_panels(cases)
    columns = min(len(panels), 3)
    rows = -(-len(panels) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(5 * columns, 4.5 * rows), squeeze=False)
    colours = {}
    for ax, (title, what, points) in zip(axes.flat, panels):
        for method, where, ns, error, stopped, bar in points:
            colour = colours.setdefault(method, f"C{len(colours)}")
            if not (math.isfinite(error) and error > 0):
                continue  # a run stopped before it had an error (Mandel's before T 0.005)
            if bar is not None:
                ax.errorbar([ns], [error], yerr=[[min(bar, 0.9 * error)], [bar]], fmt="s", color=colour, ms=6,
                            capsize=3, label=method)
            else:
                ax.plot([ns], [error], "x" if stopped else "o", color=colour, ms=7, label=method)
            if where:
                ax.annotate(where, (ns, error), fontsize=5, xytext=(3, 2), textcoords="offset points")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("cost [ns per ball and DEM step]")
        ax.set_ylabel(what, fontsize=8)
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3, which="both")
        handles, labels = ax.get_legend_handles_labels()
        unique = dict(zip(labels, handles))
        ax.legend(unique.values(), unique.keys(), fontsize=6)
    for ax in list(axes.flat)[len(panels):]:
        ax.set_visible(False)
    fig.suptitle("Error against cost (x: the run stopped; its error as far as it went; squares: ensemble means, "
                 "bars one standard error of the distance)", fontsize=9)
    _save(plt, fig, path)


def chart_section(cases, figure):
    lines = ["## Error against cost", "",
             "Every method and setting of the cases above, its error against its cost (wall time per ball and DEM "
             "step, each run's own). Terzaghi's points are labelled by Ew and damping, Mandel's by damping; a cross "
             "is a run the engine stopped with an error measured up to there; a run stopped before it had one is "
             "left out. Where msflow's auto chose coupled every=1, its point is that setting's too. The drainage "
             "sweep has no single exact answer and is not charted. The shear panels have no exact answer either: "
             f"their error is the distance of a method's mean path to {ensemble_report.REFERENCES[0]}'s (the finest "
             "reference), its bar the standard error of that distance (the pooled spread x sqrt(1/n_A + 1/n_B)); "
             "a bar that reaches the distance itself is a method the chaos does not tell from the reference.", "",
             f"![Error against cost]({figure})"]
    return lines


def _figure(figures, doc, name, draw, case):
    """Draw *case*'s figure *name* into *figures*; its path as the document links it."""
    path = os.path.join(figures, name)
    draw(case, path)
    return os.path.relpath(path, os.path.dirname(doc)) if doc else path


def write(results, doc, figures):
    """Render *results*: the figures into *figures*, the document into *doc* (skipped when None)."""
    os.makedirs(figures, exist_ok=True)
    cases = results["cases"]
    lines = ["# Accuracy: problems with an exact answer, msflow and FlowEngine on the same packings", "",
             "\n".join(h.strip() for h in results["headers"]), "",
             "This document is written by `scripts/analytic_suite.py` (issue 15)"
             + (f", rendered from the runs' results by `{results['rendered']}`" if results.get("rendered") else "")
             + ". The analytic cases are small-strain problems, not chaotic: the "
             "round-off check runs a method again with Ew x (1 + 1e-6) and shows how far its error moves. The "
             "shear is chaotic, so it is run as ensembles of replicas."
             + " The runs took " + " and ".join(f"{s / 60:.0f} min" for s in results["seconds"]) + ", on "
             "a 2-core machine running them side by side (the costs below are wall times per ball and DEM step "
             "of each run, beside its dry run in the same process).", ""]
    if "skempton" in cases:
        lines += skempton_section(cases["skempton"]) + [""]
    if "terzaghi" in cases:
        rel = _figure(figures, doc, "accuracy_terzaghi.png", terzaghi_figure, cases["terzaghi"])
        lines += terzaghi_section(cases["terzaghi"], rel) + [""]
    if "seepage" in cases:
        rel = _figure(figures, doc, "accuracy_seepage.png", seepage_figure, cases["seepage"])
        lines += seepage_section(cases["seepage"], rel) + [""]
    if "mandel" in cases:
        rel = _figure(figures, doc, "accuracy_mandel.png", mandel_figure, cases["mandel"])
        lines += mandel_section(cases["mandel"], rel) + [""]
    if "sweep" in cases:
        rel = _figure(figures, doc, "accuracy_sweep.png", sweep_figure, cases["sweep"])
        lines += sweep_section(cases["sweep"], rel) + [""]
    if "ensemble" in cases:
        rel = _figure(figures, doc, "accuracy_ensemble.png", ensemble_report.figure, cases["ensemble"])
        lines += ensemble_report.section(cases["ensemble"], rel) + [""]
    if _chart_panels(cases):
        rel = _figure(figures, doc, "accuracy_vs_cost.png", chart, cases)
        lines += chart_section(cases, rel) + [""]
    if "ensemble" not in cases:
        lines += ["## Not in these results", "",
                  "The replica ensembles of the chaotic shear (part 2, `--cases ensemble`) were not run; the chart has "
                  "no shear panel."]
    if doc:
        with open(doc, "w") as f:
            f.write("\n".join(lines) + "\n")
