"""The fluid-coupled box under YADE's MPI layer, yade.mpy: a saved box settling under gravity, its walls held
still or moving in at a constant speed (--compress), with the engine coupled; the balls split in x between the
workers, the master keeping the walls.

    yade -n -x scripts/mpi_box.py SCENE OUT.json [--np 3] [--prerun K] [--steps N] [--serial] [--dry]
    yade scripts/mpi_box.py SCENE OUT.json --interactive      (then mp.mpirun(steps, 3) at YADE's prompt)
    mpiexec -n 3 yade -n -x scripts/mpi_box.py SCENE OUT.json --np 3        (on a cluster: one rank per process)

Every rank runs this script (mp.mpirun spawns the workers, which run it too, or mpiexec starts them all). It
loads SCENE (a box specimen or a benchmark box: its TriaxialStressControllers are taken out, its Box walls given
their --compress speed), adds the engine, runs K steps in the process (every rank alike), then N steps split over NP processes
(the master and NP - 1 workers), or in one process with --serial. The master then writes to OUT.json the
pressures, the engine's last ball and wall pore forces, the pore forces each worker holds on its own balls, the
balls' positions (merged back to the master), and the wall time and the engine's timers from the second step on.
tests/yade/test_mpi.py and scripts/benchmark_mpi.py run it.
"""
import argparse
import json
import time

import numpy as np
from yade import O
from yade.wrapper import Box, InsertionSortCollider, NewtonIntegrator, PyRunner, Sphere, TriaxialStressController

from msflow import MeasurementSphereFlowEngine, engine_list, mpi_split

parser = argparse.ArgumentParser()
parser.add_argument("scene")
parser.add_argument("out")
parser.add_argument("--np", type=int, default=3)
parser.add_argument("--prerun", type=int, default=0)
parser.add_argument("--steps", type=int, default=1)
parser.add_argument("--serial", action="store_true")
parser.add_argument("--dry", action="store_true")
parser.add_argument("--mode", default="coupled")
parser.add_argument("--every", type=int, default=1)
parser.add_argument("--threads", type=int, default=0, help="the engine's threads (0: its own choice)")
parser.add_argument("--compress", type=float, default=0.0,
                    help="the walls' inward speed [m/s] (0: held still): an isotropic compression at constant rate")
parser.add_argument("--interactive", action="store_true",
                    help="build the scene ready to split and leave YADE's prompt (yade without -x): run mp.mpirun there")
parser.add_argument("--reallocate", type=int, default=0, help="mpy.REALLOCATE_FREQUENCY (the engine refuses > 0)")
parser.add_argument("--mpi-fluid", default="master", choices=("master", "workers", "check"),
                    help="the engine's mpiFluid: who updates the fluid under mpy (msflow.mpi_update)")
parser.add_argument("--dt-change", type=int, default=0,
                    help="at this step (counted from the split) every rank shortens O.dt by 10 %% (0: never)")
parser.add_argument("--thin-halo", action="store_true",
                    help="keep mpy's own halo (the engine's widening undone): the workers' update must refuse it")
parser.add_argument("--collider-label", default="collider",
                    help="the collider's label (mpy needs 'collider': another is refused, msflow.mpi_link.requireCollider)")
args = parser.parse_args()

O.load(args.scene)
O.engines = [e for e in O.engines if not isinstance(e, TriaxialStressController)]
balls = [b for b in O.bodies if isinstance(b.shape, Sphere)]
middle = np.mean([list(b.state.pos) for b in balls], axis=0)
for b in O.bodies:
    if not isinstance(b.shape, Sphere):  # (a Box wall moves across its thinnest extent, towards the balls)
        speed = args.compress if isinstance(b.shape, Box) else 0.0
        axis = int(np.argmin(list(b.shape.extents))) if isinstance(b.shape, Box) else 0
        b.state.vel = tuple(speed * np.sign(middle[axis] - b.state.pos[axis]) * np.eye(3)[axis])
        b.state.angVel = (0, 0, 0)
ids = sorted(b.id for b in balls)
collider = next(e for e in O.engines if isinstance(e, InsertionSortCollider))
collider.label = args.collider_label
collider.verletDist = 0.1 * min(b.shape.radius for b in balls)
newton = next(e for e in O.engines if isinstance(e, NewtonIntegrator))
newton.gravity = (0, -9.81, 0)
O.engines = O.engines  # (binds the labels)
flow = None if args.dry else engine_list.insert_before(
    MeasurementSphereFlowEngine(label="flow", mode=args.mode, every=args.every, permeability=1e-4,
                                threads=args.threads, verbose=False, mpiFluid=args.mpi_fluid),
    NewtonIntegrator)
if args.prerun:
    O.run(args.prerun, True)
if args.dt_change:  # (a PyRunner: it runs on every rank, in the scene mpy sends the workers)
    O.engines = O.engines + [PyRunner(iterPeriod=1, command=f"if O.iter == {O.iter + args.dt_change}: O.dt *= 0.9")]

def serial_run():
    """The run in this process: (the wall time from the second step on, None: no worker holds forces)."""
    O.run(1, True)
    if flow is not None:
        flow.resetTimers()
    start = time.perf_counter()  # (timed from the second step on, as the split run after its split)
    if args.steps > 1:
        O.run(args.steps - 1, True)
    return time.perf_counter() - start, None


def split_ready():
    """Slabs in x for the workers, walls to the master, mpy's settings (msflow.mpi_split)."""
    mp = mpi_split.ready(args.np - 1, balls, args.reallocate)
    if args.thin_halo:
        from msflow import mpi_fluid
        mpi_fluid.widenHalo = lambda margin: False  # (every rank runs this script)
    return mp


def split_run(mp):
    """The run split by mp.mpirun: (the wall time from the second step on, merge included; what each worker holds
    as its own balls' pore forces, on the master)."""
    global flow
    mp.mpirun(1, args.np, args.steps == 1)  # the split and the first step (merged back if it is the only one)
    if flow is not None and mp.rank == 0:  # (the master's engine is the live one: the same object)
        flow.resetTimers()
    start = time.perf_counter()
    if args.steps > 1:
        mp.mpirun(args.steps - 1, args.np, True)
    seconds = time.perf_counter() - start
    master = mp.rank == 0
    flow = next((e for e in O.engines if isinstance(e, MeasurementSphereFlowEngine)), None) if master else None
    # (YADE 2023.02a crashes on permF of a scene that never had a permanent force: ask only where some were set)
    sent = mp.comm.bcast(flow is not None and flow._ballForces is not None if master else None, root=0)
    own = [b.id for b in O.bodies if b is not None and isinstance(b.shape, Sphere) and b.subdomain == mp.rank] \
        if sent and not master else []
    return seconds, mp.comm.gather({i: list(O.forces.permF(i)) for i in own}, root=0)


def record(seconds, held):
    p = flow.pressures() if flow else np.zeros(max(ids) + 1)
    json.dump(dict(ids=ids, pressures=[float(p[i]) for i in ids], positions=[list(O.bodies[i].state.pos) for i in ids],
                   ballForces=np.asarray(flow._ballForces if flow else []).tolist(),
                   wallForces=np.asarray(flow._wallForces if flow else []).tolist(), updates=flow.updates if flow else 0,
                   held=None if held is None else {str(k): v for d in held for k, v in d.items()},
                   seconds=seconds, timers=flow.timers() if flow else {}, processes=1 if args.serial else args.np,
                   mpiCheck=flow.mpiCheck if flow else {}, halo=flow._workersUpdate.halo if flow else None,
                   haloMargin=flow._workersUpdate.margin if flow else None,
                   handovers=flow._workersUpdate.handovers if flow else 0,
                   workers=flow._workersUpdate.work if flow else None,
                   meanRadius=float(np.mean([O.bodies[i].shape.radius for i in ids]))),
              open(args.out, "w"))


if args.serial:
    record(*serial_run())
else:
    mp = split_ready()
    if args.interactive:
        print(f"mpi_box: ready; at the prompt: mp.mpirun(steps, {args.np}), then flow.updates, flow.meanPressure() "
              f"(on the master), mp.disconnect()", flush=True)
    else:
        try:
            seconds, held = split_run(mp)
        except BaseException:
            if mp.rank == 0:  # every rank has stopped with the engine's error: end them all, at once
                mpi_split.abortAll(mp)
            raise
        if mp.rank == 0:
            record(seconds, held)
            mp.disconnect()
