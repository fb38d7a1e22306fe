"""Can a TriaxialStressController hold its walls against the closed pore fluid?

YADE 2023.02a's :yref:`TriaxialStressController` moves a stress-controlled wall by (force error) / k_c, k_c the
summed normal stiffness of the wall's loaded contacts; it does not know the fluid. In a closed cell, moving the
servoed walls outward together by dx lowers the pore pressure by M (sum of their areas) dx / V (M = Ew, or
Ew / n with the porosity law), so the fluid is a spring k_f = M A_w (sum A) / V on wall w that the controller
ignores. Once k_f is a fair part of k_c the walls overshoot, and when the skeleton then liquefies k_c collapses
(only loaded contacts count) and the walls swing at the controller's maximum speed: the pressures swing by
hundreds of kPa. (Later YADE versions add such a term to the controller, ``fluidStiffness``; 2023.02a has none.)

Measured on the loose box specimen of ``scripts/compare_flowengine.py`` (185 balls, frictionless side walls,
4,000 steps of shear; doc/comparison.md): at k_f / k_c = 0.078 (Ew x10) every mode held the lateral stress; at
0.23 (Ew x30) the lumped mode held it but the per-ball modes lost it by 200-1,600 % at most update intervals. The
engine stops the run before its first update above :data:`DEFAULT_LIMIT` rather than let that happen silently.
"""
from yade import O
from yade.wrapper import TriaxialStressController

from .fluid_stiffness import wallStiffness

#: Largest k_f / k_c accepted by default: between 0.078, where every mode held, and 0.23, where the per-ball
#: modes did not.
DEFAULT_LIMIT = 0.15

_SIDES = (("left", 0), ("right", 0), ("bottom", 1), ("top", 1), ("back", 2), ("front", 2))


def servoedWalls(controller):
    """Ids of the walls *controller* moves to hold a stress (activated, with its axis in stressMask)."""
    return [getattr(controller, f"wall_{side}_id") for side, axis in _SIDES
            if getattr(controller, f"wall_{side}_activated") and controller.stressMask & (1 << axis)]


def contactStiffness(wallId, keep=None):
    """Summed normal stiffness [N/m] of the loaded contacts of a wall: the controller's own estimate. *keep*: a
    test of the body at the contact's other end (under yade.mpy, a worker's own balls: msflow.mpi_servo)."""
    return sum(getattr(i.phys, "kn", 0.0) for i in O.interactions.withBody(wallId)
               if i.isReal and i.phys.normalForce.norm() > 0
               and (keep is None or keep(O.bodies[i.id2 if i.id1 == wallId else i.id1])))


def worstRatio(wallIds, areas, volume, modulus):
    """(k_f / k_c, wall id, controller label, k_f, k_c) for the servoed wall of any controller in O.engines
    that fares worst, or None when no controller servoes a wall of *wallIds* (the engine's walls, whose
    areas [m2] are *areas*; *volume* [m3] is the cell's, *modulus* [Pa] the fluid's)."""
    area = dict(zip((int(i) for i in wallIds), areas))
    worst = None
    for controller in O.engines:
        if not isinstance(controller, TriaxialStressController) or controller.dead:
            continue
        walls = [w for w in servoedWalls(controller) if w in area]
        total = sum(area[w] for w in walls)
        for w in walls:
            kf = wallStiffness(modulus, area[w], total, volume)
            kc = contactStiffness(w)
            ratio = kf / kc if kc > 0 else float("inf")
            if worst is None or ratio > worst[0]:
                worst = (ratio, w, controller.label or "TriaxialStressController", kf, kc)
    return worst


def check(wallIds, areas, volume, modulus, limit):
    """Raise RuntimeError, saying what to do, when a controller's wall would face more fluid stiffness than
    *limit* x its contacts' (limit 0: never); else return :func:`worstRatio`'s answer (None with limit 0)."""
    if limit <= 0:
        return None
    worst = worstRatio(wallIds, areas, volume, modulus)
    if worst is None or worst[0] <= limit:
        return worst
    ratio, wall, label, kf, kc = worst
    raise RuntimeError(
        f"MeasurementSphereFlowEngine: the closed pore fluid is a spring of {kf:.3g} N/m on wall {wall}, "
        f"{ratio:.2g} x the {kc:.3g} N/m of contact stiffness that {label} servoes it with; its servo ignores "
        f"the fluid and loses the wall stress above about {DEFAULT_LIMIT} x (the walls overshoot, the pressures swing). "
        f"Lower fluidModulus below {modulus * limit / ratio:.3g} Pa, hold those walls at fixed velocity, or set "
        f"servoLimit=0 to run anyway.")
