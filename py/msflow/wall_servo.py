"""The servo law that msflow's cells move their stress-controlled walls by.

The walls' stress errors e_w [Pa] are cancelled, in one servo period, by the outward displacements d_w that
solve

    (k_w / A_w) d_w + (M / V) sum_j A_j d_j = e_w          for every servoed wall w,

k_w the summed normal stiffness of wall w's contacts, A_w its area, V the cell's volume and M the pore
fluid's stiffness (Ew, or Ew / n with the porosity law): moving the walls changes the pressure of the cell's
fluid by -M (sum A_j d_j) / V, and with it every wall's total stress. The solution is closed-form
(:func:`displacements`): with s = sum A_j d_j,

    s = sum(A_w^2 e_w / k_w) / (1 + (M / V) sum(A_w^2 / k_w)),    d_w = (A_w / k_w) (e_w - M s / V).

For walls moving together this is the wall's stiffness k_w + M A_w (sum A) / V
(msflow.fluid_stiffness.wallStiffness), and a difference between two walls' errors, which changes no volume,
is corrected against the contacts alone. A servo that counts the contacts only (YADE 2023.02a's
TriaxialStressController) overshoots once the fluid's spring is a fair part of them, and when the skeleton
liquefies its contacts' part collapses while the fluid's stays; one that added the fluid's spring to each
wall's stiffness alone would correct a difference between walls too slowly, by k_w / (k_w + k_f): at water's
stiffness the side walls of a box held 20 and 24 kPa for thousands of steps (measured). The cell's spring
counts the fluid in drained cells too, since over times shorter than their drainage time they are springs as
well; the servo then only converges more slowly while the fluid drains. The walls move by *gain* times d_w per period.

That cell's spring is the fluid's over times long enough for the balls to even its pressure out. Within a step
it is not: with the balls held, a closed wall that moves strains only the measurement spheres it cuts, so their
pressures, which are what push it, rise 4-13 times more than the cell's mean (tests/cpp/FluidSpringTest.cpp),
and a drained wall holds its pressure and feels none. A servo that corrects by the cell's spring each step then
moves a closed wall several times too far, and swings once the fluid outweighs the contacts: a 1 kPa step on the
closed soft column's top wall swung the pressures until the divergence guard stopped the run, where with the
measured springs the mean pressure settles at the theory's M_f / (M_f + M) within the skeleton's creep
(scripts/stability_checks.py --column, doc/method.md section 10); and it moves a drained wall too little. So
where the engine has measured it (MeasurementSphereFlowEngine.wallSpring, per-sphere modes) the servo solves
(diag(k) + K) d = A e with that matrix K of the walls' own springs instead (:func:`displacements`'s *spring*);
the cell's spring stays for the lumped mode, whose uniform pressure it is, and as the feed-forward of
*volumeChange*.

M comes from the MeasurementSphereFlowEngine in O.engines, unless the cell sets its own.
"""
import numpy as np
from yade import O

from .fluid_stiffness import cellCoupling


def fluidModulus(porosity):
    """M [Pa] of the live MeasurementSphereFlowEngine in O.engines (0 when there is none, or it is dead)."""
    engine = liveEngine()
    return engine._fluidStiffness(porosity) if engine is not None else 0.0


def liveEngine():
    """The live MeasurementSphereFlowEngine in O.engines, or None."""
    from .engine import MeasurementSphereFlowEngine
    return next((e for e in O.engines if isinstance(e, MeasurementSphereFlowEngine) and not e.dead), None)


def wallSpring(groups):
    """The live engine's measured fluid stiffness on *groups* of wall ids [N/m] (its ``wallSpring``), or None."""
    engine = liveEngine()
    return engine.wallSpring(groups) if engine is not None else None


def displacements(errors, areas, stiffness, modulus, volume, volumeChange=0.0, spring=None):
    """Outward displacements [m] of the servoed walls that cancel their stress *errors* [Pa] (module
    docstring); *stiffness* [N/m] is each wall's contacts' (a wall touching nothing counts as a millionth of
    the stiffest, so that it moves at its speed cap), *modulus* M [Pa] the fluid's, *volume* [m3] the cell's.
    *volumeChange* [m3]: what the walls the servo does not move (a platen shearing the specimen) will change
    the volume by in the period; the fluid's pressure change from it is corrected ahead (without it a
    proportional servo trails a steady shear by the pressure one period's compression makes, over the gain:
    2 kPa at water's stiffness, measured). *spring* [N/m]: the walls' own fluid stiffness matrix, measured (module
    docstring), solved with instead of the cell's M A_w A_j / V."""
    e, a = np.asarray(errors, float), np.asarray(areas, float)
    k = np.asarray(stiffness, float)
    k = np.maximum(k, max(1e-6 * float(k.max(initial=0.0)), 1e-30))
    c = cellCoupling(modulus, volume)
    e = e - c * volumeChange
    if spring is not None:
        return np.linalg.solve(np.diag(k) + np.asarray(spring, float), a * e)
    s = float(np.sum(a * a * e / k)) / (1.0 + c * float(np.sum(a * a / k)))
    return a / k * (e - c * s)


def speeds(displacement, span, gain, caps):
    """Outward speeds [m/s]: *gain* x *displacement* over the servo period *span* [s], each within +-cap."""
    v = gain * np.asarray(displacement, float) / span
    return np.clip(v, -np.asarray(caps, float), np.asarray(caps, float))


def boxSpeeds(walls, size, stressed, targets, stiffness, porosity, volumeChange, gain, maxSpeed, measured=True):
    """Outward speeds [m/s] of a box's *stressed* walls, one servo step (O.dt) of the law above: *walls* the six
    ids in aabbWalls order (x-, x+, y-, y+, z-, z+), *size* [m] the box's inner size, *stressed* the (k, axis,
    out) of the walls to move (out: +1 for a face whose outward normal points along +axis), *targets* [Pa] their
    total stresses (compression positive), *stiffness* [N/m] their contacts', *porosity* the cell's, *volumeChange*
    [m3] what the other walls do to the volume in the step; with *measured* the engine's own wall springs
    (:func:`wallSpring`). The speed cap *maxSpeed* is shared by the axes in proportion to the box's size, as
    YADE's controller shares its max_vel. One function for BoxCell's servo and msflow.mpi_servo's."""
    area = np.array([size[1] * size[2], size[0] * size[2], size[0] * size[1]])
    errors = [out * O.forces.f(walls[k])[axis] / area[axis] - t for (k, axis, out), t in zip(stressed, targets)]
    spring = wallSpring([[walls[k]] for k, _, _ in stressed]) if measured else None
    d = displacements(errors, [area[axis] for _, axis, _ in stressed], stiffness, fluidModulus(porosity),
                      float(np.prod(size)), volumeChange, spring)
    cap = 3.0 * size / size.sum() * maxSpeed
    return speeds(d, O.dt, gain, [cap[axis] for _, axis, _ in stressed])
