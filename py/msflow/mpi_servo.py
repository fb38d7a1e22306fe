"""A box's stress-controlled walls under YADE's MPI layer, :mod:`yade.mpy`, and in one process alike: the side
walls held at a total stress by msflow's servo law (:mod:`msflow.wall_servo`), the top platen moved in at a
constant speed, the bottom still: the box's undrained shear (scripts/triaxial_mpi.py).

Under mpy the master holds the walls and each worker its balls' contacts with them. mpy adds the workers'
contact forces to the master's walls in ``isendRecvForces``, just before NewtonIntegrator, so a controller that
runs before it sees none of them (YADE's TriaxialStressController under mpy: doc/user-guide.md). This servo runs
right after that sum, on every rank: each worker adds up its own balls' contact stiffness on each wall, mpy's
communicator sums those on the master, and the master, whose force container now holds the walls' totals
(contacts and pore forces), solves the servo law for the side walls' speeds; NewtonIntegrator moves the walls
and mpy copies them to the workers (``MASTER_UPDATE_STATES``, :func:`msflow.mpi_link.followWalls`). In one
process the same step runs from a :yref:`PyRunner` just before NewtonIntegrator, where the box's own servo
(:meth:`msflow.box_cell.BoxCell.box_servo`) runs: the split run and the serial one are one method.

The servo also keeps the test's rows (the walls' stresses, the mean pore pressure), on the master, where the
whole of both is known.
"""
import sys

import numpy as np
from yade import O, Vector3
from yade.wrapper import NewtonIntegrator, PyRunner, Sphere

from . import mpi_link, wall_servo
from .box_cell import faces
from .servo_check import contactStiffness

#: The servos of this process, by label: a PyRunner's command finds its servo here on every rank (the script
#: that built it ran on each).
servos = {}

#: Steps between two sums of the walls' contact stiffness (YADE's controller refreshes its own as often).
STIFFNESS_PERIOD = 10


def ownStiffness(walls, rank=None):
    """The summed normal stiffness [N/m] of each wall's loaded contacts with the balls this process owns (all of
    them with *rank* None; under mpy those of subdomain *rank*: a worker also holds its neighbours' copies)."""
    keep = (lambda b: isinstance(b.shape, Sphere)) if rank is None else \
        (lambda b: isinstance(b.shape, Sphere) and b.subdomain == rank)
    # (a wall that meets none of a worker's balls is not there)
    return np.array([contactStiffness(w, keep) if w < len(O.bodies) and O.bodies[w] is not None else 0.0
                     for w in walls])


class SideServo(object):
    """The side walls of a box at the total stress *sigma3* [Pa], the top platen moving in at *platenSpeed*
    [m/s], the bottom still (module docstring). *walls*: the six wall ids in aabbWalls order; *ballVolume* [m3]:
    the balls' (the fluid's stiffness follows the porosity with the porosity law; a master under mpy holds no
    balls); *maxSpeed* [m/s]: the walls' speed cap (as YADE's controller's max_vel, shared by the axes as the
    box's servo shares it); *gain*: the part of the servo law's correction made per step (1: the box's default);
    *rowPeriod*: steps between two rows (the first after that many steps; strains from the servo's first step)."""

    def __init__(self, walls, sigma3, platenSpeed, ballVolume, maxSpeed, gain=1.0, rowPeriod=50, label="sideServo"):
        self.walls, self.sigma3, self.platenSpeed = [int(w) for w in walls], float(sigma3), float(platenSpeed)
        self.ballVolume, self.maxSpeed, self.gain = float(ballVolume), float(maxSpeed), float(gain)
        self.rowPeriod, self.label = int(rowPeriod), label
        self.rows, self.calls, self.stiffness, self.firstStiffness = [], 0, np.zeros(len(self.walls)), None
        self.height0 = self.volume0 = None
        self.onRow = None  # (called with each row as it is kept, on the master: a script's progress line)
        servos[label] = self

    def install(self):
        """Put the servo's PyRunner (labelled *label*) just before NewtonIntegrator; under mpy it hands the step
        to the hook after mpy's force sum (:meth:`runner`)."""
        engines = [e for e in O.engines if e.label != self.label]
        k = next(j for j, e in enumerate(engines) if isinstance(e, NewtonIntegrator))
        command = f"import msflow.mpi_servo; msflow.mpi_servo.servos[{self.label!r}].runner()"
        engines.insert(k, PyRunner(iterPeriod=1, command=command, label=self.label))
        O.engines = engines

    def runner(self):
        if not mpi_link.active():
            self.step(None)
            return
        mp = sys.modules["yade.mpy"]
        if not getattr(mp.isendRecvForces, "msflowServos", False):  # (every rank wraps it at the same step)
            _hookForceSum(mp)
        mpi_link.splitReady()

    def step(self, comm):
        """One step: the stiffness summed (over *comm*, mpy's communicator, when split), then on the master (or
        the one process) the walls' speeds set and, every rowPeriod steps, a row kept. Until a wall has a loaded
        contact the stiffness is summed again at every step (the servo law moves a wall that touches nothing at
        its speed cap)."""
        if self.calls % STIFFNESS_PERIOD == 0 or not self.stiffness.any():
            own = ownStiffness(self.walls, None if comm is None else comm.rank)
            self.stiffness = own if comm is None else comm.allreduce(own)  # (every rank then agrees on the next sum)
        self.calls += 1
        if comm is not None and comm.rank != 0:
            return
        if self.firstStiffness is None:
            lo, hi = faces(self.walls)
            self.firstStiffness, self.height0, self.volume0 = self.stiffness.tolist(), hi[1] - lo[1], np.prod(hi - lo)
        self.setSpeeds()
        if self.calls % self.rowPeriod == 0:
            self.rows.append(self.row())
            if self.onRow is not None:
                self.onRow(self.rows[-1])

    def setSpeeds(self):
        lo, hi = faces(self.walls)
        size = hi - lo
        side = [(k, k // 2, -1.0 if k % 2 == 0 else 1.0) for k in (0, 1, 4, 5)]  # (x-, x+, z-, z+)
        platen = -size[0] * size[2] * self.platenSpeed * O.dt  # (what the platen does to the volume in the step)
        v = wall_servo.boxSpeeds(self.walls, size, side, [self.sigma3] * 4, [self.stiffness[k] for k, _, _ in side],
                                 1.0 - self.ballVolume / float(np.prod(size)), platen, self.gain, self.maxSpeed)
        for (k, a, o), vk in zip(side, v):
            vel = Vector3(0, 0, 0)
            vel[a] = o * float(vk)
            O.bodies[self.walls[k]].state.vel = vel
        O.bodies[self.walls[3]].state.vel = Vector3(0, -self.platenSpeed, 0)
        O.bodies[self.walls[2]].state.vel = Vector3(0, 0, 0)

    def row(self):
        """The test's state now: axial strain, the walls' total stresses [Pa] (compression positive), the mean pore
        pressure [Pa] of the live engine (0 without one) and the effective mean stress."""
        lo, hi = faces(self.walls)
        size = hi - lo
        f = [O.forces.f(w) for w in self.walls]
        sx = 0.5 * (f[1][0] - f[0][0]) / (size[1] * size[2])
        sz = 0.5 * (f[5][2] - f[4][2]) / (size[0] * size[1])
        sa = 0.5 * (f[3][1] - f[2][1]) / (size[0] * size[2])
        engine = wall_servo.liveEngine()
        u = engine.meanPressure() if engine is not None and engine.updates else 0.0
        s3 = 0.5 * (sx + sz)
        return dict(iter=O.iter, time=O.time, axialStrain=1.0 - float(size[1]) / self.height0, sigmaX=sx, sigmaZ=sz,
                    sigmaAxial=sa, q=sa - s3, u=u, pEffective=(sa + 2.0 * s3) / 3.0 - u,
                    volumetricStrain=1.0 - float(np.prod(size)) / self.volume0)


def _hookForceSum(mp):
    """Run every servo of this process right after mpy's ``isendRecvForces`` (which mpy's runner looks up in its
    module at each step), with mpy's communicator."""
    original = mp.isendRecvForces

    def isendRecvForces():
        original()
        for servo in list(servos.values()):
            servo.step(mp.comm)

    isendRecvForces.msflowServos = True
    mp.isendRecvForces = isendRecvForces
