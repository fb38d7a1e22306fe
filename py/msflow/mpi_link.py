"""The engine under YADE's MPI layer, :mod:`yade.mpy`: the master computes the fluid, the workers serve it.

After ``mp.mpirun`` splits the scene, the master (rank 0) keeps the walls and every worker the balls of its
subdomain (plus mirror copies of its neighbours'). The engine's PyRunner runs on every rank at the same steps
(its schedule comes with the scene). On the master it is the live engine, which runs the fluid update on all
balls at once; whatever it needs of the balls it asks the workers for while they wait in :func:`serve`:

======================  ========================================================================================
request                 a worker's reply
======================  ========================================================================================
``balls``               its own balls' ids, radii and masses
``positions``           its own balls' ids and centres
``contactStiffness``    its own balls' ids and contact stiffness (SceneBodies.contactStiffness)
``contacts``            its own balls' ends of real interactions (for contactsPerBall)
``wallForces`` (ids)    its partial force on each of those walls (what ``mpy`` adds on the master after the engine)
``forces`` (per rank)   none: it sets its own balls' pore forces as permanent forces
``done`` (period)       a failure no reply carried yet (setting its forces), or None; then the master's verdict
                        (any such failure) comes back, the update is over, and its PyRunner takes the master's
                        next interval
======================  ========================================================================================

With ``mpiFluid='workers'`` (:mod:`msflow.mpi_update`) four more requests let the workers update their own
spheres (:mod:`msflow.mpi_fluid`): ``widen`` (the halo's margin), ``handover`` (the master's core: its
parameters, walls and state), ``update`` (the time step and the wall positions; the reply is the walls' forces
and the worker's balls' state) and ``ballForces`` (the check's: the worker's balls' pore forces).

So the fluid update is the serial engine's, on the same numbers: its answer does not depend on the number of
workers (tests/yade/test_mpi.py). What is distributed is the DEM; the fluid runs on the master's cores
(``threads``). Every request is one ``bcast`` and one ``gather`` (or ``scatter``) on ``mpy``'s communicator; an
error on either side goes to every rank, which then raises it, so no rank is left waiting.
"""
import sys

import numpy as np
from yade import O
from yade.wrapper import PyRunner, Sphere

from . import mpi_fluid


class WorkerError(RuntimeError):
    """A worker could not answer the master's request (its message names the rank and the cause)."""


def _mpy():
    return sys.modules.get("yade.mpy")


def active():
    """True while the scene is split by ``yade.mpy`` over more than one process."""
    mp = _mpy()
    return bool(mp is not None and getattr(O, "splitted", False) and getattr(mp, "numThreads", 1) > 1
                and getattr(mp, "comm", None) is not None)


def rank():
    return int(_mpy().rank)


def refuseReallocation():
    """Bodies that migrate between subdomains would take their pore forces with them unseen: refuse it."""
    if getattr(_mpy(), "REALLOCATE_FREQUENCY", 0) > 0:
        raise RuntimeError("MeasurementSphereFlowEngine under yade.mpy: mpy.REALLOCATE_FREQUENCY > 0 moves balls between "
                           "subdomains, which the engine does not follow yet: set mpy.REALLOCATE_FREQUENCY = 0 "
                           "(the default)")


def splitReady():
    """What every rank checks and sets at each split step, before mpy's ``sendRecvStates`` (idempotent): the
    collider mpy needs (:func:`requireCollider`, once per process) and the walls that follow the master
    (:func:`followWalls`)."""
    global _colliderChecked
    if not _colliderChecked:  # (every rank at its first split step; not again at every step)
        requireCollider()
        _colliderChecked = True
    followWalls()


_colliderChecked = False


def requireCollider():
    """mpy's collision detection across subdomains finds the collider by its label, ``collider`` (as YADE's mpy
    examples label it). Without it YADE 2023.02a splits the scene with no intersections: every worker then sees
    neither the walls nor its neighbours' balls, no contact force reaches the master's walls and the fluid has
    no halo, all without an error (measured: a box's side walls felt no force at all)."""
    from yade.wrapper import InsertionSortCollider
    if not any(isinstance(e, InsertionSortCollider) and e.label == "collider" for e in O.engines):
        raise RuntimeError("under yade.mpy the InsertionSortCollider must be labelled 'collider' (mpy finds it by that "
                           "label; without it the workers see neither the walls nor each other): give it "
                           "label='collider' before mp.mpirun")


def followWalls():
    """Let the workers' copies of the master's bodies follow them at every step (mpy's MASTER_UPDATE_STATES):
    the walls the fluid sees, on the master, and those the workers' contacts see must be the same walls. YADE
    2023.02a's ``sendRecvStates`` then returns on the master before the barrier the workers wait in (every rank
    hangs at the next collective: doc/notes/mpy.md); the master's barrier is added here. Idempotent; every rank
    calls it from the engine's first update after the split, before that step's ``sendRecvStates``."""
    mp = _mpy()
    mp.MASTER_UPDATE_STATES = True
    original = mp.sendRecvStates
    if getattr(original, "msflowBarrier", False):
        return

    def sendRecvStates():
        original()
        if mp.rank == 0 and mp.MASTER_UPDATE_STATES:
            mp.comm.barrier()

    sendRecvStates.msflowBarrier = True
    mp.sendRecvStates = sendRecvStates


class MasterLink(object):
    """The master's side: requests to the workers, answered only while an update is under way (the workers
    serve only then)."""

    def __init__(self):
        self.open = False

    @property
    def comm(self):
        return _mpy().comm

    def begin(self):
        self.open = True

    def ask(self, request, payload=None, between=None):
        """Every worker's reply to *request*, in rank order (the master's own is left out); *between(comm)* is the
        master's part of a collective call that the workers make while they answer (a communicator's split)."""
        if not self.open:
            raise RuntimeError(f"MeasurementSphereFlowEngine under yade.mpy: the workers answer '{request}' only during "
                               "the engine's update (they run the DEM otherwise); ask on the master, from the update")
        self.comm.bcast((request, payload), root=0)
        if between is not None:
            between(self.comm)
        replies = self.comm.gather(None, root=0)[1:]
        failed = [r for r in replies if isinstance(r, WorkerError)]
        if failed:
            raise failed[0]
        return replies

    def scatter(self, perRank):
        """Send the k-th item of *perRank* (one per worker) to worker k + 1."""
        self.comm.bcast(("forces", None), root=0)
        self.comm.scatter([None] + list(perRank), root=0)

    def finish(self, period, error=None):
        """End the update: the workers return to the DEM (with the interval till the next update), or raise *error*;
        a worker that failed since its last reply (setting its forces) says so here, and every rank raises it."""
        if self.open:
            self.open = False
            self.comm.bcast(("done", (int(period), None if error is None else f"{type(error).__name__}: {error}")), root=0)
            failed = [r for r in self.comm.gather(None, root=0)[1:] if r is not None]
            late = failed[0] if failed and error is None else None
            self.comm.bcast(None if late is None else str(late), root=0)  # (so that every worker stops with it)
            if late is not None:
                raise late


class WorkerBalls(object):
    """A worker's own balls (of its subdomain, mirror copies excluded), read in bulk, and their pore forces."""

    def __init__(self):
        from .scene_bodies import SceneBodies
        own = sorted(b.id for b in O.bodies if b is not None and b.subdomain == rank() and isinstance(b.shape, Sphere))
        self.bodies = SceneBodies(own, [], warn=None)

    def positions(self):
        gathered = self.bodies.gather()
        if gathered is None:  # mpy's collider erased or copied mirror bodies: the rows moved, the own balls did not
            self.bodies.scan()
            gathered = self.bodies.gather()
        return gathered[0]

    def contactEnds(self):
        own = set(self.bodies.ballIds.tolist())
        return sum((i.id1 in own) + (i.id2 in own) for i in O.interactions if i.isReal)


def _reply(balls, request, payload):
    b = balls.bodies
    if request == "balls":
        return b.ballIds, b.radii, b.masses
    if request == "positions":
        return b.ballIds, balls.positions()
    if request == "contactStiffness":
        return b.ballIds, b.contactStiffness()
    if request == "contacts":
        return balls.contactEnds()
    if request == "wallForces":
        present = {int(x.id) for x in O.bodies if x is not None}
        return np.array([tuple(O.forces.f(int(i))) if int(i) in present else (0.0, 0.0, 0.0) for i in payload]).reshape(-1, 3)
    raise ValueError(f"unknown request {request!r}")


_fluids = {}  # key -> the worker's share of the fluid, once the master handed the update over (msflow.mpi_fluid)


def _fluidReply(key, request, payload):
    """The requests of the workers' own fluid update (msflow.mpi_update on the master)."""
    if request == "widen":
        mpi_fluid.widenHalo(payload)
        return None
    if request == "handover":
        if payload["newComm"]:
            comm = _mpy().comm.Split(1, rank())  # (collective: the master's part is its own split)
        elif key in _fluids:
            comm = _fluids[key].comm
        else:
            raise RuntimeError("the master handed the fluid over again, but this worker never had it")
        _fluids[key] = mpi_fluid.WorkerFluid(comm, payload)
        return _fluids[key].checkHalo()
    held = _fluids.get(key)
    if held is None or held.subdomain is not O.subD:
        raise RuntimeError("the master asked for a fluid update that was not handed over to this subdomain")
    if request == "update":
        return held.update(*payload)
    return held.ballForces()


_workers = {}  # key -> (the subdomain, its WorkerBalls)
_FLUID = ("widen", "handover", "update", "ballForces")


def _balls(key):
    held = _workers.get(key)
    if held is None or held[0] is not O.subD:  # (a new split, after a merge, gives the worker a new subdomain)
        held = _workers[key] = (O.subD, WorkerBalls())
    return held[1]


def serve(key):
    """A worker's part of one fluid update: answer the master until it says ``done``. Its own failures are sent,
    not raised (a raising worker would leave the others waiting): the master raises them on every rank."""
    comm = _mpy().comm
    failed = None  # a failure that no reply carried yet (setting the forces has none)
    while True:
        request, payload = comm.bcast(None, root=0)
        if request == "done":
            period, error = payload
            comm.gather(failed, root=0)
            late = comm.bcast(None, root=0)
            _keepSchedule(key, period)
            if error is not None or late is not None:
                raise RuntimeError(f"MeasurementSphereFlowEngine (rank {rank()}): the fluid update failed: {error or late}")
            return
        try:
            if request == "forces":
                forces = comm.scatter(None, root=0)
                if forces is not None and failed is None:
                    _balls(key).bodies.ballForces.set(forces)
                continue
            reply = _fluidReply(key, request, payload) if request in _FLUID else _reply(_balls(key), request, payload)
        except Exception as err:
            reply = WorkerError(f"rank {rank()} could not answer '{request}': {type(err).__name__}: {err}")
            if request == "forces":
                failed = reply
                continue
        comm.gather(reply, root=0)


def _keepSchedule(key, period):
    """The worker's copy of the engine's PyRunner runs when the master's does: the master may change its interval."""
    for e in O.engines:
        if isinstance(e, PyRunner) and repr(key) in e.command:
            e.iterPeriod = period
