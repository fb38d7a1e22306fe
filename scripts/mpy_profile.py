"""Where a YADE step goes under yade.mpy, without the fluid engine: YADE's engine timers per rank, in one
process or split, on a saved box held still (its TriaxialStressController taken out), and the interactions
each worker holds (doc/performance.md, *More than one process*).

    yade -n -x scripts/mpy_profile.py BOX --np 1        (one process)
    yade -n -x scripts/mpy_profile.py BOX --np 3        (the master and 2 workers)
    yade -n -x scripts/mpy_profile.py BOX --np 3 --nice-master   (the master's threads at the lowest priority)
    yade -n -x scripts/mpy_profile.py BOX --np 1 --remake-interactions   (the collider's order of interactions)

Each rank prints one line per measure, "mpy_profile: ..." (every rank runs this script; mp.mpirun spawns the
workers). Open MPI's own settings go in its environment (OMPI_MCA_mpi_yield_when_idle=1, for one).
"""
import argparse
import os
import time

from yade import O
from yade.wrapper import InsertionSortCollider, Sphere, TriaxialStressController

from msflow import mpi_split

parser = argparse.ArgumentParser()
parser.add_argument("box")
parser.add_argument("--np", type=int, default=3)
parser.add_argument("--steps", type=int, default=200)
parser.add_argument("--nice-master", action="store_true", help="every thread of the master at nice 19")
parser.add_argument("--remake-interactions", action="store_true",
                    help="one process: clear the interactions first, the collider makes them again (in its order; the "
                         "contacts' shear forces restart from zero)")
args = parser.parse_args()

O.load(args.box)
O.engines = [e for e in O.engines if not isinstance(e, TriaxialStressController)]
balls = [b for b in O.bodies if isinstance(b.shape, Sphere)]
collider = next(e for e in O.engines if isinstance(e, InsertionSortCollider))
collider.label, collider.verletDist = "collider", 0.1 * min(b.shape.radius for b in balls)
O.engines = O.engines  # (binds the labels)


def timed(run, rank):
    """The engines' times [ms per step] and the wall time of *run*(steps), after 10 steps untimed."""
    run(10)
    for e in O.engines:
        e.execTime = 0
    start = time.perf_counter()
    run(args.steps)
    wall = (time.perf_counter() - start) / args.steps
    times = ", ".join(f"{e.label or e.__class__.__name__} {e.execTime / args.steps / 1e6:.2f}" for e in O.engines)
    print(f"mpy_profile: {args.np} process(es), rank {rank}: {times} ms per step; wall {1e3 * wall:.2f} ms per step",
          flush=True)


def interactions(rank):
    """The interactions this rank's InteractionLoop visits (potential ones too: O.interactions.all()), the real
    ones, and its bodies."""
    held = list(O.interactions.all())
    print(f"mpy_profile: {args.np} process(es), rank {rank}: {len(held)} interactions, "
          f"{sum(1 for i in held if i.isReal)} real; {sum(1 for b in O.bodies if b is not None)} bodies", flush=True)


if args.np == 1:
    if args.remake_interactions:
        O.interactions.clear()
    O.timingEnabled = True
    timed(lambda n: O.run(n, True), 0)
    interactions(0)
else:
    mp = mpi_split.ready(args.np - 1, balls)
    mp.YADE_TIMING = True  # (mpy then also prints its own tables)
    mp.mpirun(1, args.np, False)
    if mp.rank == 0 and args.nice_master:  # (a process's priority is per thread on Linux: YADE's run is a thread)
        for tid in os.listdir("/proc/self/task"):
            os.setpriority(os.PRIO_PROCESS, int(tid), 19)
    timed(lambda n: mp.mpirun(n, args.np, False), mp.rank)
    interactions(mp.rank)
    mp.comm.barrier()
    if mp.rank == 0:
        mp.disconnect()
