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
well; the servo then only converges more slowly while the fluid drains. The walls move by *gain* times d_w per period,
within their speed caps (:func:`cappedSpeeds`).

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


def floored(stiffness):
    """The walls' contact stiffnesses [N/m], a wall touching nothing counted as a millionth of the stiffest (so that
    it moves at its speed cap). Where no wall touches anything (a liquefied cell) that leaves 1e-30, and the walls'
    common motion is then a difference of two numbers 1e30 times its size (the module docstring's e_w - M s / V):
    round-off. It is what lets a liquefied cylinder's pressure swing and diverge after N_L at water's modulus; a
    floor from the fluid's spring (1e-12 of M A_w^2 / V) mends that, but it also moves the liquefied loose
    cylinder's monotonic test (doc/validation.md), where no wall touches anything now and then, so it waits for
    that page's rerun."""
    k = np.asarray(stiffness, float)
    return np.maximum(k, max(1e-6 * float(k.max(initial=0.0)), 1e-30))


def displacements(errors, areas, stiffness, modulus, volume, volumeChange=0.0, spring=None):
    """Outward displacements [m] of the servoed walls that cancel their stress *errors* [Pa] (module
    docstring); *stiffness* [N/m] is each wall's contacts' (:func:`floored` puts a floor under a wall touching
    nothing), *modulus* M [Pa] the fluid's, *volume* [m3] the cell's. *volumeChange* [m3]: what the walls the
    servo does not move (a platen shearing the specimen) will change the volume by in the period; the fluid's
    pressure change from it is corrected ahead (without it a proportional servo trails a steady shear by the
    pressure one period's compression makes, over the gain: 2 kPa at water's stiffness, measured). *spring*
    [N/m]: the walls' own fluid stiffness matrix, measured (module docstring), solved with instead of the cell's
    M A_w A_j / V."""
    e, a = np.asarray(errors, float), np.asarray(areas, float)
    c = cellCoupling(modulus, volume)
    k = floored(stiffness)
    e = e - c * volumeChange
    if spring is not None:
        return np.linalg.solve(np.diag(k) + np.asarray(spring, float), a * e)
    s = float(np.sum(a * a * e / k)) / (1.0 + c * float(np.sum(a * a / k)))
    return a / k * (e - c * s)


def cappedSpeeds(errors, areas, stiffness, modulus, volume, span, gain, caps, volumeChange=0.0, spring=None):
    """Outward speeds [m/s] of the servoed walls: :func:`displacements` made at *gain* per servo period *span* [s],
    each wall within +-its cap [m/s] (the other arguments are :func:`displacements`'). A wall whose speed would
    pass its cap moves at the cap, the fastest over it first, and the walls left are solved again with its
    displacement known, as the sheared platen's is (*volumeChange*, or through *spring*).

    Why not clip each wall's speed alone: walls that share a closed cell's fluid correct a difference of
    their errors by a change of shape, which changes no volume; clipping one of them leaves the others' share of
    that change, and the difference is a change of volume, which the stiff fluid answers at M / V per m3. A
    liquefied specimen's walls have almost no contacts, so their shape correction is large and reaches the caps.
    Solved again, the free walls keep the volume the law asks while the capped one moves the shape (a liquefied
    cylinder at water's modulus still loses its pressure after N_L where no wall touches anything: see
    :func:`floored`). Walls the fluid does not couple are each solved alone, and then this is the clipping of
    each, to the bit; so are walls within their caps."""
    e, a, cap = np.asarray(errors, float), np.asarray(areas, float), np.asarray(caps, float)
    k = floored(stiffness)  # over all the walls, as displacements' is
    K = None if spring is None else np.asarray(spring, float)
    v = np.zeros(len(e))
    fixed = []
    while len(fixed) < len(e):
        free = [i for i in range(len(e)) if i not in fixed]
        d_fixed = v[fixed] * span / gain
        if K is None:
            change = volumeChange + float(np.sum(a[fixed] * d_fixed))
            d = displacements(e[free], a[free], k[free], modulus, volume, change)
        else:
            push = K[np.ix_(free, fixed)] @ d_fixed if fixed else 0.0
            d = displacements(e[free] - push / a[free], a[free], k[free], modulus, volume, volumeChange,
                              K[np.ix_(free, free)])
        w = gain * d / span
        with np.errstate(divide='ignore', invalid='ignore'):  # a cap of 0 holds its wall: over is inf, or 0 at rest
            over = np.nan_to_num(np.abs(w) / cap[free], nan=0.0, posinf=np.inf)
        j = int(np.argmax(over))
        if not over[j] > 1.0:
            v[free] = w
            break
        v[free[j]] = np.sign(w[j]) * cap[free[j]]
        fixed.append(free[j])
    return v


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
    cap = 3.0 * size / size.sum() * maxSpeed
    return cappedSpeeds(errors, [area[axis] for _, axis, _ in stressed], stiffness, fluidModulus(porosity),
                        float(np.prod(size)), O.dt, gain, [cap[axis] for _, axis, _ in stressed], volumeChange, spring)
