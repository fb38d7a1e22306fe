"""The engine's checks, which stop a run before it goes wrong silently: the DEM step against the contacts and
the fluid together (:mod:`msflow.fluid_stiffness`), the walls' servos against the closed fluid
(:mod:`msflow.servo_check`), and the pressures against what the scene can hold (:mod:`msflow.divergence`)."""
import math

import numpy as np
from yade import O

from . import divergence
from . import fluid_stiffness
from .servo_check import check as checkServo


class EngineChecks(object):
    """The checks' findings, kept between updates (they feed the divergence message's likely causes)."""

    def __init__(self):
        self.stableDt = None         # the critical DEM step last found [s]
        self.stableEvery = None      # the longest stable update interval last found [DEM steps]
        self.servoRatio = None       # the worst fluid / contact stiffness of a servoed wall
        self.rebuilt()

    def rebuilt(self):
        """A new core: its fluid stiffness is not measured yet, and the bound is read again."""
        self.stepMeasured = False    # O.dt passed against the fluid's stiffness measured on the core
        self.fluidEigenvalue = None  # that stiffness's largest eigenvalue over the ball masses [1/s2]
        self.bound = None            # (the divergence bound [Pa], the update it was read at)
        self.preparedStress = None   # the walls' contact stress at the first check [Pa]

    def judge(self, eng):
        """At the first update after a (re)build and whenever O.dt or the damping changes: check O.dt and the
        walls' servos, choose the wall images and the interval. Until the checks pass they run at every update:
        a stopped run stops again."""
        self.timeStep(eng)
        self.servo(eng)
        damping, images = eng._damping(), eng._wallImages()
        if eng._core is not None and bool(eng._core.wallImages) != images:
            eng._core.wallImages = images
            why = "graded balls" if images and eng._bodies.graded else f"NewtonIntegrator's damping {damping:g}"
            eng._log(f"MeasurementSphereFlowEngine: wall images {'on' if images else 'off'} ({why})")
        if eng.forceModel == "consistent" and not images and damping < divergence.MIN_DAMPING and eng._mode != "lumped":
            eng._log(f"MeasurementSphereFlowEngine: NewtonIntegrator's damping {damping:g} is below "
                     f"{divergence.MIN_DAMPING:g}: the seepage force's one-sided fits at the walls can feed the balls "
                     "energy that nothing takes away; wallImages=True fits them two-sided (doc/method.md section 10); "
                     "the run stops if its pressures diverge")
        every = self.every(eng)
        if eng._every is not None and every != eng._every:
            eng._log(f"MeasurementSphereFlowEngine: every {eng._every} -> {every} (O.dt {O.dt:.3g} s, damping "
                     f"{damping:g})")
        eng.__dict__.update(_every=every, _judged=(O.dt, damping))
        eng.iterPeriod = every

    @staticmethod
    def ballStiffness(eng):
        """Each ball's own spring k_f [N/m] against its sphere's fluid (msflow.fluid_stiffness.ballStiffness)."""
        return fluid_stiffness.ballStiffness(eng._fluidStiffness(), eng._bodies.radii, eng._core.sphereRadii())

    @staticmethod
    def cellPorosity(eng, volume):
        """The cell's porosity (fluid_stiffness.cellPorosity) from the engine's balls."""
        return fluid_stiffness.cellPorosity(4.0 / 3.0 * math.pi * eng._bodies.volumeWeightSum, volume)

    def timeStep(self, eng):
        """Stop before a leapfrog step that the contacts and the fluid's spring together make unstable. Before the
        core's first update each ball's own spring is all there is to go on; from then on the fluid's stiffness
        is measured on the core's linearised update (its largest eigenvalue: collective motions of neighbours load
        the fluid several times more than one ball does, msflow.fluid_stiffness), at each judgement and once
        right after the first update."""
        bodies, core = eng._bodies, eng._core
        masses, contacts = bodies.masses, bodies.contactStiffness()
        measured = core is not None and eng._mode != "lumped" and core.diagnostics()["updates"] > 0
        if measured:
            lam = fluid_stiffness.largestEigenvalue(core.fluidStiffnessProduct, masses)
            crit = fluid_stiffness.coupledCriticalStep(masses, contacts, lam)
            spring = (f"the fluid's stiffness, measured on its update, has a largest eigenvalue of {lam:.3g} 1/s2 over "
                      f"the ball masses")
        else:
            crit = fluid_stiffness.criticalStep(masses, contacts, self.ballStiffness(eng))
            spring = f"the fluid is a spring of up to {float(np.max(self.ballStiffness(eng), initial=0)):.3g} N/m on a ball"
        # (measured only once passed: a run stopped here stops again at its next update)
        self.stableDt, self.stepMeasured = crit, measured and O.dt <= crit
        self.fluidEigenvalue = lam if measured else None
        if O.dt > crit:
            raise RuntimeError(
                f"MeasurementSphereFlowEngine: O.dt = {O.dt:.3g} s exceeds {crit:.3g} s, the critical step of the balls' "
                f"contacts and the pore fluid together ({spring}: msflow.fluid_stiffness). Set "
                f"O.dt below {crit:.3g} s (YADE's usual margin: {0.5 * crit:.3g} s), or lower fluidModulus.")

    def every(self, eng):
        """The interval asked for, or the one that keeps the held pore forces stable (msflow.fluid_stiffness)."""
        self.stableEvery = fluid_stiffness.stableEvery(eng._bodies.masses, self.ballStiffness(eng), O.dt, eng._damping())
        return eng.every if eng.every > 0 else self.stableEvery

    def servo(self, eng):
        """Stop before a TriaxialStressController that ignores the fluid's stiffness starts swinging its walls."""
        if not eng._core.wallCount() or not eng.servoLimit:
            return  # (a drained cell is checked too: over times shorter than its drainage time it is a spring)
        bodies = eng._bodies
        balls, wallPos = bodies.gather() or (None, bodies.wallPositionsOnly())
        try:
            areas, _, volume = eng._core.cellGeometry(wallPos, eng._interior(balls, wallPos))
        except ValueError:  # an open cell: its fluid is no spring on the walls
            return
        worst = checkServo(bodies.coreWallIds(), areas, volume, eng._fluidStiffness(self.cellPorosity(eng, volume)),
                           eng.servoLimit)
        self.servoRatio = worst[0] if worst else None

    def bounded(self, eng, balls, wallPos):
        """Stop the run, naming the likely cause, once a pressure is past what the scene can hold (msflow.divergence)."""
        lumped = eng._mode == "lumped"
        if lumped:
            u = np.array([eng._lumped.pressure]) if eng._lumped.pressure is not None else np.zeros(0)
        else:
            u = eng._core.pressures()
        if not len(u):
            return
        k = int(np.argmax(np.abs(u)))
        largest = abs(float(u[k]))
        cached = self.bound  # the walls' stresses change slowly: re-read them now and then
        if cached is not None and largest < 0.5 * cached[0] and eng._updates - cached[1] < 50:
            return
        bodies = eng._bodies
        weight = bodies.volumeWeights
        mean = float(np.dot(weight, u) / bodies.volumeWeightSum) if not lumped and len(weight) else 0.0
        stresses = np.asarray(self._wallStresses(eng, balls, wallPos), dtype=float)
        if self.preparedStress is None:  # the stress the specimen was prepared at: its walls' contacts at the first check
            self.preparedStress = float(np.max(stresses)) if len(stresses) and np.all(np.isfinite(stresses)) else 0.0
        limit = divergence.bound(np.append(stresses, self.preparedStress), eng.drainedPressure, eng.fluidModulus, mean,
                                 eng._fluidStiffness(), sealed=eng._mode == "undrained")
        self.bound = (limit, eng._updates)
        if largest <= limit:
            return
        ball = int(bodies.ballIds[k]) if not lumped else -1
        raise FloatingPointError(divergence.message(f"update {eng._updates + 1} (O.iter {O.iter})", largest, ball,
                                                    limit, self.likelyCauses(eng, ball)))

    def likelyCauses(self, eng, ball=-1):
        """The settings that can have made the run diverge, worst first (msflow.divergence.causes); *ball*: the
        diverging sphere's (-1: none, the lumped cell)."""
        d = eng._core.diagnostics() if eng._mode != "lumped" else {"darcyStep": 0.0, "stableStep": 0.0}
        if eng.darcyScheme == "implicit":  # (stable at any step: its step is no cause)
            d = {"darcyStep": 0.0, "stableStep": 0.0}
        contacts = eng._bodies.contactsPerBall()
        layer = ball >= 0 and len(eng.drainedWalls) and ball in eng._wallLayer(list(eng.drainedWalls))
        return divergence.causes(eng._every or 1, self.stableEvery, d["darcyStep"], d["stableStep"], O.dt,
                                 self.stableDt, self.servoRatio, eng.servoLimit, eng._damping(), eng.forceModel,
                                 contacts, eng._wallImages(), ball if layer else None, eng.drainedGap)

    @staticmethod
    def _wallStresses(eng, balls, wallPos):
        """Normal stress [Pa] of the contacts on each wall of a closed cell (the force on it less this engine's
        pore force, over the wetted area), or nothing when the walls close no cell."""
        try:
            areas, inward, _ = eng._core.cellGeometry(wallPos, eng._interior(balls, wallPos))
        except ValueError:
            return []
        ids = eng._bodies.coreWallIds()
        forces = eng._bodies.wallForceTotals(ids)
        if eng._wallForces is not None and np.shape(eng._wallForces) == forces.shape:
            forces = forces - eng._wallForces
        return np.abs(np.einsum("ij,ij->i", forces, inward)) / np.maximum(areas, 1e-300)
