"""When pore pressures have left physics: the bound past which the engine stops a run.

A pore pressure is held by the stresses around it: the skeleton's, which the walls' contacts carry, and the
fluid's own mean. In a sound run no sphere's pressure strays from them by more than the grain-scale scatter,
and the widest measured was about 5 x (an undrained isotropic compression of equal balls: -274 .. +241 kPa with
a mean of 37 kPa and walls' contacts at up to 60 kPa, doc/method.md section 9); a liquefied specimen's pressure
is its mean, a dilating dense one's -229 kPa stays below its 370 kPa of axial contact stress. Without loaded
walls, a pressure beyond the fluid modulus Ew would need a volumetric strain beyond 100 %. The bound is therefore

    factor x max(largest contact stress on a wall, |mean pressure|, |drained pressure|)   if that is > 0,
    factor x Ew                                                                           otherwise,

the walls' stress taken as the larger of now and the engine's first update (the stress the specimen was
prepared at): an agitated box's wall contacts swing between 1.5 and 37 kPa from one update to the next, and
its spheres scatter to 130 kPa at once (the graded box of tests/yade/test_graded.py, 673 balls grown to
20 kPa, was stopped as diverged by the instantaneous stress alone; with the first update's 37 kPa its largest
sphere stays at 0.36 of the bound), and the mean counted up to M x 0.1 (M the fluid's stiffness against bulk
strain: a volumetric strain of 10 %, far beyond any triaxial test's), so that a pressure diverging everywhere
at once is caught too,

with factor :data:`FACTOR` = 10: twice the widest sound scatter, and far below the 1e20 Pa that a diverging
run reaches before a NaN. Sealed spheres (mode ``undrained``: no flow between any two) are allowed more, at
least M x :data:`SEALED_STRAIN`: each holds the pressure of its own pores' compression, and in a graded
packing a void can close: on a 2,000-ball box of radii r (1 +- 0.5) under shear (scripts/benchmark_engine.py
--fuzz 0.5, mode undrained), the bound of 10 x the walls' stress stopped a sound run at one sphere's collapse. The walls' pore forces are left out on purpose: a diverging field loads the walls
too, and a bound that grew with it let a diverging consolidation run on for 20,000 updates (measured).
"""
import math

import numpy as np

FACTOR = 10.0
#: Volumetric strain a sealed sphere may reach before its pressure counts as diverged: half its pores
#: closed (a packing's porosity is 0.35-0.55).
SEALED_STRAIN = 0.25


def bound(wallStresses, drainedPressure, fluidModulus, meanPressure=0.0, fluidStiffness=None, factor=FACTOR,
          sealed=False):
    """Largest plausible |pore pressure| [Pa]; *wallStresses* are the normal stresses of the walls' contacts [Pa],
    *fluidStiffness* M [Pa] (default: *fluidModulus*); *sealed*: no flow between spheres."""
    s = np.abs(np.asarray(wallStresses, dtype=float))
    s = s[np.isfinite(s)]
    stiffness = fluidStiffness or fluidModulus
    mean = min(abs(meanPressure), 0.1 * stiffness) if math.isfinite(meanPressure) else 0.0
    loaded = max(float(s.max()) if len(s) else 0.0, abs(drainedPressure), mean)
    limit = factor * (loaded if loaded > 0 else fluidModulus)
    return max(limit, SEALED_STRAIN * stiffness) if sealed else limit


#: Local damping below which the consistent (seepage) pore force was measured to pump energy into the balls
#: (doc/method.md section 10: unstable at 0, 0.05, 0.2 and 0.4 on a closed column of 1,000 balls at Ew 1x its
#: constrained modulus; the paper's triaxial runs at 0.7 are not).
MIN_DAMPING = 0.5


#: Local damping that held the Mandel column's drained walls without drainedGap (doc/accuracy.md: every run at
#: 0.2 stopped, none at 0.7): below it, a diverging sphere that cuts a drained wall names the drained layer.
DRAINED_LAYER_DAMPING = 0.7


def drained_layer(ball, damping):
    """The sentence for a diverging sphere, of ball *ball*, that cuts a drained wall (without drainedGap)."""
    return (f"the sphere of ball {ball} cuts a drained wall, where a ball nearing the wall compresses its own sphere "
            "and the seepage force pushes it on to the drain: real negative modes of the coupled system wherever the "
            "layer's contacts hold less than that push, which only Darcy flow to the wall drains (doc/method.md "
            "section 10, 8.): set drainedGap=True, or raise NewtonIntegrator's damping from "
            f"{damping:g} (the Mandel column held at {DRAINED_LAYER_DAMPING:g}) or the permeability")


#: Contacts per ball below which the balls carry no skeleton (a frictional packing at rest has 4 to 6): their
#: measurement spheres then read the strain of balls flying past each other (a 20,000-ball box stopped 42,000
#: steps into its compaction, at 0.38 contacts per ball, put 4.5 MPa into a sphere at the 4th update).
MIN_CONTACTS = 2.0


def not_a_packing(contactsPerBall):
    """The sentence for a scene of fewer than :data:`MIN_CONTACTS` contacts per ball (the engine warns of it at
    its first update and names it when a run diverges)."""
    return (f"the balls are not a packing yet ({contactsPerBall:.2g} contacts per ball): consolidate the specimen "
            "before the fluid is coupled")


def causes(every, stableEvery, darcyStep, stableDarcyStep, dt, stableDt, servoRatio, servoLimit, damping=1.0,
           forceModel="consistent", contactsPerBall=None, wallImages=False, drainedLayerBall=None, drainedGap=False):
    """The settings that can make a run diverge, worst first, as sentences naming what to change;
    *drainedLayerBall*: the diverging sphere's ball when that sphere cuts a drained wall, which with wall images
    and without *drainedGap* names the drained layer."""
    found = []
    if (drainedLayerBall is not None and forceModel == "consistent" and wallImages and not drainedGap
            and damping < DRAINED_LAYER_DAMPING):
        found.append((DRAINED_LAYER_DAMPING / max(damping, 0.01), drained_layer(drainedLayerBall, damping)))
    if contactsPerBall is not None and contactsPerBall < MIN_CONTACTS:
        found.append((MIN_CONTACTS / max(contactsPerBall, 0.01), not_a_packing(contactsPerBall)))
    if forceModel == "consistent" and damping < MIN_DAMPING and not wallImages:
        found.append((MIN_DAMPING / max(damping, 0.01), f"the seepage force's one-sided fits at the walls (forceModel "
                                                         f"'consistent' without wallImages) feed the balls energy, and "
                                                         f"NewtonIntegrator's damping {damping:g} is below the "
                                                         f"{MIN_DAMPING:g} that outweighed it (doc/method.md section 10): "
                                                         "set wallImages=True, or raise the damping"))
    if stableDt and dt > stableDt:
        found.append((dt / stableDt, f"O.dt {dt:.3g} s exceeds the critical step of contacts and fluid together, "
                                     f"{stableDt:.3g} s: lower O.dt"))
    if darcyStep > stableDarcyStep > 0:
        found.append((darcyStep / stableDarcyStep, f"the Darcy step {darcyStep:.3g} s exceeds its stability bound "
                                                   f"{stableDarcyStep:.3g} s: turn substepping on or lower every"))
    if stableEvery and every > stableEvery:
        found.append((every / stableEvery, f"every={every} exceeds {stableEvery}, the interval at which pore forces "
                                           "held between updates stay stable in this scene: set every=0 or lower it"))
    if servoRatio is not None and servoLimit and servoRatio > servoLimit:
        found.append((servoRatio / servoLimit, f"a TriaxialStressController servoes a wall whose closed fluid is a "
                                               f"spring {servoRatio:.2g} x its contacts' stiffness (limit {servoLimit:g}): "
                                               "its walls overshoot; use BoxCell.fluid_servo() or hold them"))
    if not found:
        return ["none of the engine's own bounds is exceeded: check the DEM itself (O.dt, damping, the walls' "
                "engines) and the scene's input"]
    return [text for _, text in sorted(found, reverse=True)]


def message(where, largest, ball, limit, reasons):
    return (f"MeasurementSphereFlowEngine: the pore pressure diverged at {where}: {largest:.3g} Pa in the sphere of "
            f"ball {ball}, beyond {limit:.3g} Pa ({FACTOR:g} x the largest stress the scene can hold; msflow.divergence). "
            "Likely cause: " + "; ".join(reasons) + ".")
