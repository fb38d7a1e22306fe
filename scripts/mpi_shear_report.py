"""The box's undrained shear under yade.mpy against the serial run: scripts/triaxial_mpi.py in turn in one
process and split, on the same specimen, and doc/mpi-shear.md with its figure.

    /usr/bin/python3 scripts/mpi_shear_report.py --specimen BOX [--steps 2000] [--workers 2,4] [--out results/mpi-shear]
                                                 [--cost-specimen BIGBOX --cost-steps 200]

mpy's split makes again the contacts that cross two subdomains (ball-wall, and ball-ball between two slabs: their
shear forces restart from zero), so the split run is a different run from the serial one from its first step.
The serial run that matches it makes the same contacts again at the same step (triaxial_mpi.py
--reset-contacts); the split run is compared with that one, and the difference is set against the serial run's
own sensitivity to round-off: the same serial run with every ball's coordinates moved by one unit in the last
place (--perturb-ulp). Each split run is timed against the serial one in the same session; every run is one
process after another, on one core thread each. With --cost-specimen the same shear of a second box is timed
alone: in one process and split over 2 workers, the fluid by the master and by the workers.
"""
import argparse
import json
import os
import subprocess
import sys

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

SCRIPT = os.path.join(REPO, "scripts", "triaxial_mpi.py")


def run(name, out, specimen, steps, row, *options):
    """One run of triaxial_mpi.py into out/name; returns its run.json."""
    where = os.path.join(out, name)
    cmd = ["yade", "-n", "-x", SCRIPT, specimen, "--steps", str(steps), "--row", str(row), "--out", where,
           "--no-plots"] + [str(o) for o in options]
    print("mpi_shear_report:", " ".join(cmd), flush=True)
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                          env=dict(os.environ, OMP_NUM_THREADS="1"), timeout=7200)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stdout[-3000:]}")
    return json.load(open(os.path.join(where, "run.json")))


def series(record, key):
    return np.array([r[key] for r in record["rows"]])


def largest(a, b, key, scale):
    return float(np.abs(series(a, key) - series(b, key)).max() / scale)


def within(a, b, scale, tol=1e-6):
    """Steps from the split to the last row before the first whose u differs from *b*'s by more than *tol* x
    *scale* (the k-th row, from 0, is at step (k + 1) x the row period)."""
    past = np.nonzero(np.abs(series(a, "u") - series(b, "u")) > tol * scale)[0]
    if not len(past):
        return a["steps"]
    rows = a["rows"]
    return int(past[0]) * (rows[1]["iter"] - rows[0]["iter"])


def line(workers, label, rec, ref, serial):
    """A row of the table: *rec* against the reference *ref*."""
    s3 = ref["sigma3"]
    return (f"| {workers} | {label} | {largest(rec, ref, 'u', s3):.1e} | {within(rec, ref, s3)} | "
            f"{largest(rec, ref, 'q', s3):.1e} | "
            f"{np.abs(np.array(rec['positions']) - np.array(ref['positions'])).max():.1e} | "
            f"{rec['secondsPerStep']:.4f} | {rec['secondsPerStep'] / serial['secondsPerStep']:.2f} |")


def measure(args):
    runs = dict(serial=run("serial", args.out, args.specimen, args.steps, args.row, "--serial"))
    for w in args.workers:
        np_ = w + 1
        runs[f"reset{w}"] = run(f"serial-reset-{w}", args.out, args.specimen, args.steps, args.row, "--serial",
                                "--reset-contacts", "--np", np_)
        runs[f"ulp{w}"] = run(f"serial-reset-ulp-{w}", args.out, args.specimen, args.steps, args.row, "--serial",
                              "--reset-contacts", "--perturb-ulp", "--np", np_)
        for fluid in ("master", "workers"):
            runs[f"split{w}-{fluid}"] = run(f"split-{w}-{fluid}", args.out, args.specimen, args.steps, args.row,
                                            "--np", np_, "--mpi-fluid", fluid)
    if args.cost_specimen:
        for name, options in (("serial", ("--serial",)), ("split-master", ("--np", 3, "--mpi-fluid", "master")),
                              ("split-workers", ("--np", 3, "--mpi-fluid", "workers"))):
            runs[f"cost-{name}"] = run(f"cost-{name}", args.out, args.cost_specimen, args.cost_steps, args.cost_steps,
                                       *options)
    return runs


def costSection(runs, args):
    """The timing of the second box, or nothing without one."""
    if "cost-serial" not in runs:
        return ""
    serial = runs["cost-serial"]
    rows = [f"| {label} | {runs[name]['secondsPerStep']:.3f} | {serial['secondsPerStep'] / runs[name]['secondsPerStep']:.2f} |"
            for name, label in (("cost-serial", "one process"), ("cost-split-master", "2 workers, mpiFluid='master'"),
                                ("cost-split-workers", "2 workers, mpiFluid='workers'"))]
    best = max(serial["secondsPerStep"] / runs[n]["secondsPerStep"] for n in ("cost-split-master", "cost-split-workers"))
    return f"""
## Cost at {serial['balls']:,} balls

The same shear of `{os.path.basename(serial['specimen'])}` ({serial['balls']:,} balls), {serial['steps']} steps, timed alone
(seconds per step from the second step on; speed-up = the serial time over the run's). On this 2-core machine
the master and 2 workers share two cores: the best split run is {best:.2f} times as fast as one process (issue 17
asks 1.6). What the split gains with a core per worker is not measured here.

| run | s per step | speed-up over one process |
|---|---|---|
{chr(10).join(rows)}
"""


def report(runs, args, header):
    serial = runs["serial"]
    s3 = serial["sigma3"]
    rows = []
    for w in args.workers:
        ref = runs[f"reset{w}"]
        shared = ", more processes than cores" if w + 1 > (os.cpu_count() or 1) else ""
        rows.append(line(f"{w} workers{shared}", "serial, contacts made again (reference)", ref, ref, serial))
        rows.append(line("", "serial, contacts made again, coordinates + 1 ulp", runs[f"ulp{w}"], ref, serial))
        for fluid in ("master", "workers"):
            rows.append(line("", f"split, mpiFluid='{fluid}'", runs[f"split{w}-{fluid}"], ref, serial))
        rows.append(line("", "serial, as loaded (contacts kept)", serial, ref, serial))
    said = []
    for w in args.workers:
        ref, ulp = runs[f"reset{w}"], runs[f"ulp{w}"]
        splits = [runs[f"split{w}-{f}"] for f in ("master", "workers")]
        said.append(f"* {w} workers: a one-ulp move of every coordinate of the serial run grows to "
                    f"{largest(ulp, ref, 'u', s3):.1e} sigma3 in u over {args.steps} steps, past 1e-6 sigma3 after "
                    f"{within(ulp, ref, s3)} steps; the split runs (the fluid by the master, by the workers) depart by "
                    f"{largest(splits[0], ref, 'u', s3):.1e} and {largest(splits[1], ref, 'u', s3):.1e}, past 1e-6 "
                    f"sigma3 after {within(splits[0], ref, s3)} and {within(splits[1], ref, s3)} steps: "
                    f"{largest(splits[0], ref, 'u', s3) / largest(ulp, ref, 'u', s3):.1f} and "
                    f"{largest(splits[1], ref, 'u', s3) / largest(ulp, ref, 'u', s3):.1f} times the round-off's own.")
    ratios = [largest(runs[f"split{w}-{f}"], runs[f"reset{w}"], "u", s3) / largest(runs[f"ulp{w}"], runs[f"reset{w}"], "u", s3)
              for w in args.workers for f in ("master", "workers")]
    verdict = ("So the split runs are the serial run to within its own sensitivity to round-off (at most "
               f"{max(ratios):.1f} times it), which the shear's chaos amplifies past 1e-6 sigma3 in a few hundred steps: "
               "issue 17's 1e-6 sigma3 at every output holds only as long as it holds between two serial runs that "
               "differ by one ulp." if max(ratios) <= 3.0 else
               f"So a split run departs from the serial one by up to {max(ratios):.1f} times what round-off alone "
               "does: more than summation order explains.")
    side = max(max(abs(r["sigmaX"] - s3), abs(r["sigmaZ"] - s3)) for rec in runs.values() for r in rec["rows"]) / s3
    last = serial["rows"][-1]
    text = f"""# The box's undrained shear under yade.mpy

{header}
`scripts/triaxial_mpi.py` on `{os.path.basename(args.specimen)}` ({serial['balls']:,} balls, sigma3 = {s3 / 1e3:.1f} kPa from
its controller): the side walls held at sigma3 (total stress) by msflow's servo after mpy's force sum
(msflow.mpi_servo), the top platen moving in at {serial['velocity']} m/s, the bottom still, the engine coupled every
{serial['every']} step in a closed cell; {args.steps} steps, a row every {args.row}. The balls are split in x between the
workers, the walls kept by the master.

## Same answer

mpy's split makes again the contacts that cross two subdomains (ball-wall, and ball-ball between two slabs: their
shear forces restart from zero), so the split run departs from the serial run from its first step. The serial
run that makes the same contacts again at the same step (`--reset-contacts`) is the reference; the serial run's
own sensitivity to round-off is that run with every ball's coordinates moved by one unit in the last place
(`--perturb-ulp`). Largest differences over the rows from the reference: the mean pore pressure u over sigma3,
and the steps over which u stays within 1e-6 sigma3 of it; the deviator q over sigma3; the balls' final positions
in metres; then the time per step (from the second step on) and its ratio to the serial run's, each run in
turn in this session, the engine on one core thread.

| workers | run | u / sigma3 | steps within 1e-6 sigma3 | q / sigma3 | positions [m] | s per step | / serial |
|---|---|---|---|---|---|---|---|
{chr(10).join(rows)}

What it says:

{chr(10).join(said)}
* {verdict}

At the end of the serial run: axial strain {100 * last['axialStrain']:.3f} %, q = {last['q'] / 1e3:.2f} kPa,
u = {last['u'] / 1e3:.2f} kPa; the side walls' total stress stayed within {100 * side:.2f} % of sigma3 in every row of
every run.

![u and q, and the differences from the reference](figures/mpi-shear.png)
{costSection(runs, args)}"""
    open(args.doc, "w").write(text)
    os.makedirs(os.path.join(os.path.dirname(args.doc), "figures"), exist_ok=True)
    figure(runs, args, os.path.join(os.path.dirname(args.doc), "figures", "mpi-shear.png"))


def figure(runs, args, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    s3 = runs["serial"]["sigma3"]
    w = args.workers[0]
    ref = runs[f"reset{w}"]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    e = 100 * series(ref, "axialStrain")
    for name, label in ((f"reset{w}", "serial (contacts made again)"), (f"split{w}-master", f"split, {w} workers")):
        ax[0].plot(100 * series(runs[name], "axialStrain"), series(runs[name], "u") / 1e3, label=f"u, {label}")
        ax[0].plot(100 * series(runs[name], "axialStrain"), series(runs[name], "q") / 1e3, "--", label=f"q, {label}")
    ax[0].set_xlabel("axial strain, %")
    ax[0].set_ylabel("kPa")
    ax[0].legend(fontsize=8)
    for name, label in (("serial", "serial, contacts kept"), (f"ulp{w}", "serial + 1 ulp"),
                        (f"split{w}-master", "split, mpiFluid='master'"), (f"split{w}-workers", "split, mpiFluid='workers'")):
        d = np.abs(series(runs[name], "u") - series(ref, "u")) / s3
        ax[1].semilogy(e, np.maximum(d, 1e-17), label=label)
    ax[1].set_xlabel("axial strain, %")
    ax[1].set_ylabel("|u - u_reference| / sigma3")
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--specimen", required=True)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--row", type=int, default=50)
    ap.add_argument("--workers", default="2", help="worker counts, comma-separated (default 2)")
    ap.add_argument("--cost-specimen", default=None, help="a second box to time the shear on (e.g. 100,000 balls)")
    ap.add_argument("--cost-steps", type=int, default=200)
    ap.add_argument("--out", default=os.path.join(REPO, "results", "mpi-shear"))
    ap.add_argument("--doc", default=os.path.join(REPO, "doc", "mpi-shear.md"))
    ap.add_argument("--report-from", default=None, help="a runs.json of an earlier call: only write the report")
    argv = sys.argv[1:] if argv is None else argv
    args = ap.parse_args(argv)
    args.workers = [int(w) for w in args.workers.split(",")]
    for name in ("specimen", "cost_specimen"):
        if getattr(args, name) and not os.path.exists(getattr(args, name)):
            ap.error(f"--{name.replace('_', '-')}: no file {getattr(args, name)}")
    os.makedirs(args.out, exist_ok=True)
    from msflow import provenance
    if args.report_from:
        saved = json.load(open(args.report_from))
        header, runs = saved["header"], saved["runs"]
    else:
        header = provenance.header(REPO, ["/usr/bin/python3", "scripts/mpi_shear_report.py"] + argv)
        runs = measure(args)
        json.dump(dict(header=header, runs=runs), open(os.path.join(args.out, "runs.json"), "w"))
    report(runs, args, header)
    print("mpi_shear_report: wrote", args.doc)


if __name__ == "__main__":
    main()
