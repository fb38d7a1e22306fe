"""The box's undrained triaxial shear under YADE's MPI layer, yade.mpy: a saved box specimen (its
TriaxialStressController's walls and confining stress), the side walls held at that total stress by msflow's
servo (msflow.mpi_servo), the top platen moving in at --velocity, the bottom still, the engine coupled in a
closed cell; the balls split in x between the workers, the master keeping the walls.

    yade -n -x scripts/triaxial_mpi.py SPECIMEN --np 3 [--steps 2000 | --strain 0.2] [--out DIR]
    yade -n -x scripts/triaxial_mpi.py SPECIMEN --serial            (the same test in one process)
    mpiexec -n 3 yade -n -x scripts/triaxial_mpi.py SPECIMEN --np 3     (on a cluster: one rank per process)
    yade scripts/triaxial_mpi.py SPECIMEN --np 3 --interactive      (then mp.mpirun(steps, 3) at YADE's prompt)

Every rank runs this script (mp.mpirun spawns the workers, which run it too, or mpiexec starts them all). It
loads SPECIMEN (a box made by scripts/make_specimens.py or the triaxial scripts, or a benchmark box of
scripts/benchmark_engine.py), runs --prerun steps in the process (every rank alike), then --steps split over
--np processes (the master and --np - 1 workers), or in one process with --serial. The master writes to DIR
history.csv (a row every --row steps: axial strain, the walls' total stresses, q, the mean pore pressure),
run.json (the rows, the time per step, the servo's first summed contact stiffness, the balls' final positions,
None for balls a split scene not merged back holds on the workers)
and shear.png. Two options make the serial run comparable with a split one (scripts/mpi_shear_report.py):
--reset-contacts takes out, after the prerun, the contacts that mpy's split makes again (ball-wall, and
ball-ball between two slabs), and --perturb-ulp moves every ball's coordinates by one unit in the last place,
the round-off that the split's other summation order stands for.
"""
import argparse
import csv
import json
import os
import sys
import time

import numpy as np
from yade import O
from yade.wrapper import InsertionSortCollider, NewtonIntegrator, Sphere, TriaxialStressController

from msflow import MeasurementSphereFlowEngine, box_cell, engine_list, mpi_servo, mpi_split, provenance

parser = argparse.ArgumentParser()
parser.add_argument("specimen")
parser.add_argument("--out", default="results/triaxial_mpi")
parser.add_argument("--np", type=int, default=3, help="processes: the master and NP - 1 workers")
parser.add_argument("--serial", action="store_true", help="run in one process")
parser.add_argument("--steps", type=int, default=2000)
parser.add_argument("--strain", type=float, default=None,
                    help="the axial strain to reach instead of --steps (the steps it takes at --velocity and O.dt)")
parser.add_argument("--prerun", type=int, default=0, help="steps in the process before the split")
parser.add_argument("--velocity", type=float, default=0.01, help="the top platen's speed [m/s] (default 0.01)")
parser.add_argument("--row", type=int, default=50, help="steps between two rows")
parser.add_argument("--mode", default="coupled")
parser.add_argument("--every", type=int, default=1)
parser.add_argument("--permeability", type=float, default=1e-3, help="k [m/s] (default 1e-3)")
parser.add_argument("--threads", type=int, default=1, help="the engine's threads")
parser.add_argument("--mpi-fluid", default="master", choices=("master", "workers", "check"),
                    help="the engine's mpiFluid: who updates the fluid under mpy (msflow.mpi_update)")
parser.add_argument("--dry", action="store_true", help="no engine: the DEM alone")
parser.add_argument("--gain", type=float, default=1.0, help="the side walls' servo gain (msflow.mpi_servo)")
parser.add_argument("--reset-contacts", action="store_true",
                    help="serial: take out after the prerun the contacts that the split of --np makes again")
parser.add_argument("--perturb-ulp", action="store_true",
                    help="serial: move every ball's coordinates by one unit in the last place after the prerun")
parser.add_argument("--progress", type=int, default=10, help="rows between two progress lines (0: none)")
parser.add_argument("--no-plots", action="store_true")
parser.add_argument("--interactive", action="store_true",
                    help="build the test ready to split and leave YADE's prompt (yade without -x): run mp.mpirun there")
args = parser.parse_args()
if args.steps < 1 or args.row < 1 or args.np < 2 or args.velocity < 0:
    parser.error("--steps and --row must be at least 1, --np at least 2, --velocity not negative")
if not os.path.isfile(args.specimen):
    parser.error(f"no specimen file {args.specimen} (a box saved by scripts/make_specimens.py --cells box, or a benchmark box)")
if (args.reset_contacts or args.perturb_ulp) and not args.serial:
    parser.error("--reset-contacts and --perturb-ulp stand for the split in a serial run: give --serial")

O.load(args.specimen)
controllers = [e for e in O.engines if isinstance(e, TriaxialStressController)]
if len(controllers) != 1:
    raise SystemExit(f"{args.specimen}: a box with one TriaxialStressController is needed (found {len(controllers)})")
tsc = controllers[0]
walls = [tsc.wall_left_id, tsc.wall_right_id, tsc.wall_bottom_id, tsc.wall_top_id, tsc.wall_back_id,
         tsc.wall_front_id]
sigma3 = abs(tsc.goal1)
if not sigma3 > 0 or not tsc.stressMask & 1:
    raise SystemExit(f"{args.specimen}: its controller holds no lateral stress (goal1 {tsc.goal1}, stressMask "
                     f"{tsc.stressMask}): the test takes sigma3 from a stress-controlled x axis")
if args.strain is not None:
    if not 0 < args.strain < 0.5 or args.velocity <= 0:
        parser.error("--strain must lie between 0 and 0.5, with a positive --velocity")
    lo, hi = box_cell.faces(walls)
    height = hi[1] - lo[1]
    args.steps = max(1, int(np.ceil(args.strain * height / (args.velocity * O.dt))))
O.engines = [e for e in O.engines if not isinstance(e, TriaxialStressController)]
balls = [b for b in O.bodies if isinstance(b.shape, Sphere)]
ballIds = sorted(b.id for b in balls)  # (a master's wrappers of its balls are stale after the split: keep the ids)
ballVolume = sum(4.0 / 3.0 * np.pi * b.shape.radius ** 3 for b in balls)
collider = next(e for e in O.engines if isinstance(e, InsertionSortCollider))
collider.verletDist = 0.1 * min(b.shape.radius for b in balls)  # (mpy's master, which holds no balls, needs it set)
collider.label = "collider"  # (mpy's parallelCollide finds the collider by this label)
O.engines = O.engines  # (binds the labels)
flow = None if args.dry else engine_list.insert_before(
    MeasurementSphereFlowEngine(label="flow", mode=args.mode, every=args.every, permeability=args.permeability,
                                threads=args.threads, verbose=False, mpiFluid=args.mpi_fluid),
    NewtonIntegrator)
servo = mpi_servo.SideServo(walls, sigma3, args.velocity, ballVolume, tsc.max_vel, args.gain, args.row)
servo.install()
started = time.perf_counter()


def progress(row):
    """A progress line on the master every --progress rows: the steps, strain, q, u, the side walls' stress."""
    kept = len(servo.rows)
    if not args.progress or kept % args.progress:
        return
    done = row["iter"] - servo.rows[0]["iter"] + args.row
    elapsed = time.perf_counter() - started
    print(f"triaxial_mpi: step {done}/{args.steps + args.prerun}  axial strain {100 * row['axialStrain']:.4f} %  "
          f"q {row['q'] / 1e3:.2f} kPa  u {row['u'] / 1e3:.3f} kPa  side walls {row['sigmaX'] / 1e3:.2f} / "
          f"{row['sigmaZ'] / 1e3:.2f} kPa  elapsed {elapsed:.0f} s  left ~{elapsed * (args.steps + args.prerun - done) / done:.0f} s",
          flush=True)


servo.onRow = progress
if args.prerun:
    O.run(args.prerun, True)


def mimicSplit():
    """What the split does to a serial run (--reset-contacts, --perturb-ulp)."""
    if args.reset_contacts:
        slab = dict(zip((b.id for b in balls), mpi_split.slabs(balls, args.np - 1)))
        for i in [i for i in O.interactions if i.isReal]:
            if slab.get(i.id1) is None or slab.get(i.id2) is None or slab[i.id1] != slab[i.id2]:
                O.interactions.erase(i.id1, i.id2)
    if args.perturb_ulp:
        for b in balls:
            b.state.pos = tuple(np.nextafter(np.array(b.state.pos), np.inf))


def timed(run):
    """The wall time [s] per step of *run*(steps) from the second step on."""
    run(1, args.steps == 1)
    if flow is not None:
        flow.resetTimers()
    start = time.perf_counter()
    if args.steps > 1:
        run(args.steps - 1, True)
    return (time.perf_counter() - start) / max(args.steps - 1, 1)


def write(seconds, processes):
    os.makedirs(args.out, exist_ok=True)
    rows = servo.rows
    with open(os.path.join(args.out, "history.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    json.dump(dict(header=provenance.header(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                            ["yade", "-n", "-x", "scripts/triaxial_mpi.py"] + sys.argv[1:]),
                   specimen=args.specimen, balls=len(ballIds), sigma3=sigma3, processes=processes, steps=args.steps,
                   prerun=args.prerun, velocity=args.velocity, mode=args.mode, every=args.every,
                   mpiFluid=args.mpi_fluid, dry=args.dry, resetContacts=args.reset_contacts,
                   perturbUlp=args.perturb_ulp, secondsPerStep=seconds, rows=rows,
                   firstStiffness=servo.firstStiffness, updates=flow.updates if flow else 0,
                   positions=[list(O.bodies[i].state.pos) if O.bodies[i] is not None else None for i in ballIds]),
              open(os.path.join(args.out, "run.json"), "w"))
    if not args.no_plots:
        plot(rows)


def plot(rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    e = 100.0 * np.array([r["axialStrain"] for r in rows])
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(e, [r["q"] / 1e3 for r in rows], label="q")
    ax[0].plot(e, [r["u"] / 1e3 for r in rows], label="mean pore pressure u")
    ax[1].plot(e, [r["sigmaX"] / 1e3 for r in rows], label="side walls x")
    ax[1].plot(e, [r["sigmaZ"] / 1e3 for r in rows], label="side walls z")
    ax[1].axhline(sigma3 / 1e3, color="k", lw=0.5, label="sigma3")
    for a, y in zip(ax, ("kPa", "total stress, kPa")):
        a.set_xlabel("axial strain, %")
        a.set_ylabel(y)
        a.legend()
    fig.suptitle(f"{len(ballIds)} balls, {'1 process' if args.serial else f'{args.np - 1} workers'}")
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "shear.png"), dpi=100)
    plt.close(fig)


if args.serial:
    mimicSplit()
    write(timed(lambda n, last: O.run(n, True)), 1)
elif args.interactive:
    mp = mpi_split.ready(args.np - 1, balls)
    print(f"triaxial_mpi: ready; at the prompt: mp.mpirun(steps, {args.np}), then servo.rows[-1] and flow.meanPressure() "
          f"(on the master), write(0, {args.np}) to save to {args.out}, mp.disconnect()", flush=True)
else:
    mp = mpi_split.ready(args.np - 1, balls)
    try:
        seconds = timed(lambda n, last: mp.mpirun(n, args.np, last))
    except BaseException:
        if mp.rank == 0:
            mpi_split.abortAll(mp)
        raise
    if mp.rank == 0:
        flow = next((e for e in O.engines if isinstance(e, MeasurementSphereFlowEngine)), None)
        write(seconds, args.np)
        mp.disconnect()
