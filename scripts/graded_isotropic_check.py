"""Undrained isotropic compression of a graded box, as a YADE user builds it (issue 11's scene).

    yade -n -x scripts/graded_isotropic_check.py [--fuzz 0.3[,0.5...]] [--modes auto,undrained,coupled1,coupled5]
        [--law paper[,porosity]] [--permeability 0[,1e-5...]] [--seeds 1] [--dense] [--engine sphereRadius='ball'] [--cache DIR]
        [--start grown|relaxed|loose] [--balls 700] [--drag off,1e-3,0] [--markdown doc/notes/graded-at-rest.md]

The box is :mod:`msflow.graded_scene`'s: ``makeCloud(rMean=2.5 mm, rRelFuzz=fuzz)`` in six ``aabbWalls``,
grown to 20 kPa by ``TriaxialStressController(internalCompaction=True)`` and left as the growth leaves it
(agitated); then the walls move in to a volumetric strain of 0.59 % while the fluid engine runs. The
expected pore pressure is M ev: Ew ev with the paper law, (Ew / n) ev with the porosity law (n the box's
porosity). One line per mode: the volume-weighted mean pressure (``meanPressure()``) over M ev, the plain
mean over it, the sphere pressures' range and spread (their largest distance from M ev, in units of it),
the share of spheres within 50 % of M ev, the spheres that took their neighbours' strain (``sparseSpheres``)
and the wall time, also over that of the same compression dry (timed first; one run each, so a few per
cent of the machine's drift are in the ratio). ``--dense`` grows the balls without friction. A packing is grown once per fuzz, seed and
state, kept in ``--cache``, and reused for every mode and run.

``--start relaxed`` takes instead :func:`msflow.benchmark_scene.consolidatedBox`'s box (``--balls`` balls of
mean radius 5 mm from the core's relaxed packing, walls servoed to 20 kPa without friction until the unbalanced
force is below 0.01, then friction 0.6): a packing at rest, where the grown box is not one. The growth's
radius controller oscillates on these stiff contacts (a radius step of 1e-3 is about eighty times the
overlap of a 20 kPa contact), so the grown box's contacts come and go (doc/method.md section 9); the count
at the start of the compression is printed. Each mode's line also gives the spread and share within 50 %
for the interior spheres and the wall spheres apart. ``--markdown`` writes the lines as a table, headed by
the commit, command and date.

``--start loose`` takes :func:`msflow.benchmark_scene.consolidatedBox`'s grown box instead (``start='grown'``:
a makeCloud grown by the controller with friction 0.6 from the start, in radius steps small enough for the
contacts to follow), a loose packing at rest. ``--law`` and ``--permeability`` take comma-separated lists:
every mode runs with each. Each line also gives the longest distance a ball travelled in the compression
(the dry compression's in brackets) and whether the engine chose wall images: a ball driven through its
cage by its pore force travels millimetres where the walls move 0.09 mm (doc/method.md section 9).
``--drag K[,K...]`` runs every mode with the engine's Darcy drag on the balls' motion relative to their
neighbours (``relativeDrag``) at the grain-scale conductivity K [m/s] (``dragPermeability``; 0: sealed pores),
and ``off`` in the list without it: what the drag does to the spread and to the balls' travel.
"""
import argparse
import builtins
import math
import os
import sys
import time

from yade import O
from yade.wrapper import PyRunner

from msflow import MeasurementSphereFlowEngine, benchmark_scene, engine_attributes, graded_scene, provenance

# Under ``yade -x`` __file__ is /usr/bin/yade (YADE execs the script in its own globals): the code object knows.
REPO = os.path.dirname(os.path.dirname(os.path.abspath((lambda: None).__code__.co_filename)))


def packing(fuzz, seed, dense, cache, start="grown", balls=700):
    """Load the box from the cache, or build it and keep it there; returns the ball ids."""
    name = f"graded-{fuzz:g}-{seed}-{'dense' if dense else 'loose'}" if start == "grown" else f"{start}-{fuzz:g}-{seed}-{balls}"
    path = os.path.join(cache, name + ".yade.gz")
    if os.path.exists(path):
        O.load(path)
        return graded_scene.ball_ids()
    if start == "grown":
        ids = graded_scene.build(fuzz, seed, dense=dense)
    else:
        benchmark_scene.consolidatedBox(nBalls=balls, seed=seed, maxSeconds=math.inf, maxSteps=200000, rRelFuzz=fuzz,
                                        start="relaxed" if start == "relaxed" else "grown")
        ids = graded_scene.ball_ids()
    os.makedirs(cache, exist_ok=True)
    O.save(path)
    return ids


def clear_pore_forces(ids):
    """A PyRunner that sets the balls' permanent forces (the pore forces) to zero at every step."""
    builtins.msflow_clear_pore_forces = lambda: [O.forces.setPermF(i, (0, 0, 0)) for i in ids]
    return PyRunner(command="msflow_clear_pore_forces()", iterPeriod=1)


def parser():
    """The command line of this script."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fuzz", default="0.3", help="makeCloud's rRelFuzz (0: equal balls); a comma-separated list runs each")
    ap.add_argument("--modes", default="auto,undrained,coupled1,coupled5",
                    help="comma-separated: auto, undrained, lumped, coupledN (coupled every N steps)")
    ap.add_argument("--law", default="paper", help="paper or porosity; a comma-separated list runs each")
    ap.add_argument("--permeability", default="0", help="k [m/s]; a comma-separated list runs each")
    ap.add_argument("--seeds", default="1")
    ap.add_argument("--dense", action="store_true", help="grow the balls without friction")
    ap.add_argument("--rest", action="store_true", help="stop every ball before the compression (the repo's tests do)")
    ap.add_argument("--drag", default="off", metavar="K[,K...]",
                    help="the engine's Darcy drag on the balls' relative motion at grain-scale conductivity K [m/s] "
                         "(relativeDrag, dragPermeability; 0: sealed); 'off': none; a comma-separated list runs each")
    ap.add_argument("--passive", action="store_true",
                    help="clear the balls' pore forces after every step: the fluid only measures (what the strain "
                         "fits read from the DEM's own motion, without the fluid's feedback)")
    ap.add_argument("--engine", action="append", default=[], metavar="NAME=VALUE",
                    help="any other engine attribute (a Python literal), e.g. --engine sphereRadius=\"'ball'\"")
    ap.add_argument("--cache", default="results/graded", help="folder keeping the grown packings")
    ap.add_argument("--start", default="grown", choices=("grown", "relaxed", "loose"),
                    help="the user's grown box (agitated), a relaxed packing consolidated to rest (dense), or a "
                         "packing grown with friction to rest (loose)")
    ap.add_argument("--balls", type=int, default=700, help="balls of the boxes at rest")
    ap.add_argument("--markdown", help="also write the results as a markdown table to this file")
    return ap


def prepare(fuzz, seed, args, extra):
    """The box of *fuzz* and *seed* in O, its balls stopped with --rest, described in a line: (ids, porosity,
    contacts per ball)."""
    ids = packing(fuzz, seed, args.dense, args.cache, args.start, args.balls)
    if args.rest:
        for i in ids:
            O.bodies[i].state.vel = O.bodies[i].state.angVel = (0, 0, 0)
    n = graded_scene.porosity(ids)
    z = graded_scene.contacts_per_ball(ids)
    state = ('dense' if args.dense else 'loose') if args.start == 'grown' else 'loose, at rest' if args.start == 'loose' else 'at rest'
    print(f"seed {seed}: {len(ids)} balls, {args.start}, rRelFuzz {fuzz:g}, porosity {n:.3f}, {z:.2f} contacts per ball, "
          f"{state}{', stopped' if args.rest else ''}{', passive fluid' if args.passive else ''}, "
          f"engine {extra or 'defaults'}", flush=True)
    return ids, n, z


def engine_kw(m, law, k, drag, extra):
    """The fluid engine's attributes for mode *m* of --modes (coupledN: coupled every N steps), pressure law *law*,
    permeability *k* and the drag's conductivity *drag* (None: no drag)."""
    kw = dict(mode=m.rstrip("0123456789"), pressureLaw=law, permeability=k, verbose=False)
    if m.startswith("coupled"):
        kw["every"] = int(m[len("coupled"):] or 1)
    if drag is not None:
        kw.update(relativeDrag=True, dragPermeability=drag)
    kw.update(extra)
    return kw


def drags(text, ap):
    """--drag's list: None for 'off', else the conductivity [m/s]."""
    out = []
    for v in text.split(","):
        try:
            out.append(None if v == "off" else float(v))
        except ValueError:
            ap.error(f"--drag: expected 'off' or a conductivity [m/s], got {v!r}")
        if out[-1] is not None and not out[-1] >= 0:
            ap.error(f"--drag: a conductivity must be >= 0, got {v!r}")
    return out


def mode_line(m, d, ev, s, wall, dry, travel, images):
    """The printed line of mode *m*: the engine's diagnostics *d*, the strain *ev*, :func:`graded_scene.summary`'s
    *s*, the wall time *wall* against the dry compression's *dry* (wall time, travel), the longest travel of a
    ball *travel* [m] and whether the engine fitted with wall *images*."""
    return (f"  {m:10s} {d['mode']:9s} every {d['every']:3d}{', images' if images else ''}: ev {100 * ev:.3f}%, "
            f"longest travel {1e6 * travel:.0f} um (dry {1e6 * dry[1]:.0f}), mean / M ev {s['mean']:.3f} "
            f"(plain {s['plainMean']:.3f}), pressures {s['minimum'] / 1e3:.0f}..{s['maximum'] / 1e3:.0f} kPa, "
            f"spread {s['spread']:.1f} x M ev, within 50%: {100 * s['within']:.0f}%, "
            f"sparse {d.get('sparseSpheres', 0)}, members {d['meanMembers']:.1f}, {wall:.1f} s ({wall / dry[0]:.2f} x dry); "
            f"interior {s['interior'][0]}: spread {s['interior'][1]:.1f}, within {100 * s['interior'][2]:.0f}%; "
            f"wall {s['wall'][0]}: spread {s['wall'][1]:.1f}, within {100 * s['wall'][2]:.0f}%")


def dry_compression(ids):
    """Keep the box as it is (for every mode) and compress it without fluid: (the wall time [s], the longest
    travel of a ball [m], the balls' starting positions by id), also printed."""
    O.saveTmp("graded")
    O.loadTmp("graded")
    start = graded_scene.positions(ids)
    t0 = time.time()
    graded_scene.compress(None)
    dry = time.time() - t0
    travel = graded_scene.longest_travel(ids, start)
    print(f"  {'dry':10s} {dry:.1f} s, {O.iter} steps, longest travel {1e6 * travel:.0f} um", flush=True)
    return dry, travel, start


def compress_mode(m, law, k, drag, args, extra, ids, n, dry):
    """Compress the kept box with the fluid in mode *m*, law *law*, permeability *k* and drag *drag* (its
    conductivity, or None) and print its line; the
    mode's entries of a row of :func:`write_markdown`: (chosen mode, every, the pressures' summary, sparse
    spheres, wall time over the dry one, longest travel [m] over the dry one's, wall images), or ("stopped", 0,
    the engine's error, 0, 0.0, nan, False) when the engine stopped the run. *dry*: :func:`dry_compression`'s."""
    O.loadTmp("graded")
    fluid = MeasurementSphereFlowEngine(label="fluid", **engine_kw(m, law, k, drag, extra))
    t0 = time.time()
    try:
        ev = graded_scene.compress(fluid, after=clear_pore_forces(ids) if args.passive else None)
    except RuntimeError:  # the engine stopped the run (YADE says "PyRunner error."; the engine keeps why)
        print(f"  {m:10s} stopped at O.iter {O.iter}: {fluid.lastError}", flush=True)
        return "stopped", 0, str(fluid.lastError), 0, 0.0, math.nan, False
    wall = time.time() - t0
    d = fluid.diagnostics()
    s = graded_scene.summary(fluid, ids, ev, fluid.fluidModulus / (n if law == "porosity" else 1.0))
    travel, images = graded_scene.longest_travel(ids, dry[2]), bool(fluid._core.wallImages)
    print(mode_line(m, d, ev, s, wall, dry, travel, images), flush=True)
    return d["mode"], d["every"], s, d.get("sparseSpheres", 0), wall / dry[0], travel / dry[1], images


def main():
    """Every fuzz, seed and mode of the command line, a line each; with --markdown, their table."""
    ap = parser()
    args = ap.parse_args()
    dragList = drags(args.drag, ap)
    if args.passive and any(d is not None for d in dragList):
        ap.error("--drag and --passive: a passive fluid puts no force on the balls")
    rows = []
    extra = engine_attributes.fromOptions(args.engine, ap)
    for fuzz, seed in [(float(f), int(k)) for f in args.fuzz.split(",") for k in args.seeds.split(",")]:
        ids, n, z = prepare(fuzz, seed, args, extra)
        dry = dry_compression(ids)
        for law in args.law.split(","):
            for k in [float(v) for v in args.permeability.split(",")]:
                for drag in dragList:
                    for m in args.modes.split(","):
                        label = f"{law}, {k:g}" + ("" if drag is None else f", drag k {drag:g}")
                        rows.append((fuzz, seed, len(ids), n, z, label, m)
                                    + compress_mode(m, law, k, drag, args, extra, ids, n, dry))
    if args.markdown:
        write_markdown(args, extra, rows)


def write_markdown(args, extra, rows):
    """The runs of this invocation as a table under a provenance header."""
    lines = ["# Undrained isotropic compression of a graded box", "",
             provenance.header(REPO, ["yade", "-n", "-x", "scripts/graded_isotropic_check.py"] + sys.argv[1:]), "",
             f"Start: {args.start}; engine {extra or 'defaults'}; drag k: the engine's Darcy drag on the balls' "
             "motion relative to their neighbours (relativeDrag) at that grain-scale conductivity (dragPermeability). "
             "Spread: the largest |u - M ev| / (M ev); within: the share of spheres "
             "within 50 % of M ev; wall spheres have a wall among their members; travel: the longest distance a ball "
             "travelled, over the dry compression's; images: the engine fitted with wall images.", "",
             "| rRelFuzz | seed | balls | porosity | contacts per ball | law, k [m/s], drag | mode (chosen, every) | mean / M ev | "
             "spread | within | interior: spread, within | wall: spread, within | sparse | travel / dry | cost / dry |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for fuzz, seed, nb, n, z, law, m, chosen, every, s, sparse, cost, travel, images in rows:
        if chosen == "stopped":  # s holds the engine's error
            lines.append(f"| {fuzz:g} | {seed} | {nb} | {n:.3f} | {z:.2f} | {law} | {m} (stopped) | {s.split(': ', 1)[-1]} "
                         "| | | | | | | |")
            continue
        chose = f"{chosen}, {every}{', images' if images else ''}"
        lines.append(f"| {fuzz:g} | {seed} | {nb} | {n:.3f} | {z:.2f} | {law} | {m} ({chose}) | {s['mean']:.3f} | "
                     f"{s['spread']:.1f} | {100 * s['within']:.0f} % | {s['interior'][1]:.1f}, {100 * s['interior'][2]:.0f} % | "
                     f"{s['wall'][1]:.1f}, {100 * s['wall'][2]:.0f} % | {sparse} | {travel:.1f} | {cost:.2f} |")
    with open(args.markdown, "w") as f:
        f.write("\n".join(lines) + "\n\n")


if __name__ == "__main__":
    main()
