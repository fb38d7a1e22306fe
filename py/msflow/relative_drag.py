"""Darcy's drag on a ball's motion relative to the grains around it (the engine's ``relativeDrag``).

The paper's pore forces are the pressure's: each ball takes -V grad u / phi, the seepage force of the fluid
flowing through the skeleton as a whole. A ball that moves through its cage while its neighbours stand still
(a rattler of a loose or graded packing, a ball of a drained wall's layer) pushes the pore fluid aside as it
goes, and in a saturated packing that flow is resisted as any flow through the pores is, by Darcy's law. With
n = 1 - phi the porosity, k the hydraulic conductivity [m/s] and gamma_w = rho_w g, the fluid acts on the solid
of a unit volume of mixture with (n^2 gamma_w / k) (v_f - v_s); a ball of volume V carries V / phi of that
volume, so a ball moving at w relative to the fluid around it feels

    F = -beta w,        beta = n^2 gamma_w V / (k phi)    [N s/m]                      (:func:`coefficient`)

Here w is the ball's velocity relative to the grains around it, whose pores hold that fluid: its displacement
over the last fluid update relative to its measurement sphere's members' affine motion
(``FluidCore.relativeMotion``), over the update's interval. Rigid and affine motion give none.

beta / m is large: for a quartz ball of radius 2.5 mm at phi 0.6 and k = 1e-3 m/s the relaxation time m / beta
is about 0.3 ms, a hundred DEM steps; sealed (k -> 0) it is zero. A drag held over the next interval T as
-beta w would overshoot once beta T / m > 2, so the force is the one that takes out, over T, the part g of w
that the drag alone would take out, exactly:

    F = -m g w / T,     g = 1 - exp(-beta T / m)                                       (:func:`forces`)

which is -beta w where beta T / m is small. One more bound keeps it stable where it is large: a ball's
reference is a weighted sum of its members' displacements, so a mode in which neighbours move against each
other has a relative motion up to *reach* times a ball's own (``RelativeMotion.reach``, 2 for a ball at its
members' centroid, more near a wall). An explicit drag that takes out g of it per interval overshoots where
g x reach > 1 (without this bound, on commit d313802, the sealed limit of coupled every=1 diverged on the loose
graded boxes of scripts/graded_isotropic_check.py --drag 0), so g is at most 1 / reach. That bound acts only where the relaxation time is
within a few intervals: such balls then follow their neighbours within a few intervals instead of one.
Fluid and skeleton then move together at the grain scale, as a saturated packing does, while the pressures
still come from the spheres' strains; the drag is a dissipation only (it does no work on a ball that moves
with its neighbours).

k here is the grain-scale conductivity (``dragPermeability``, by default the engine's ``permeability``): an
undrained test's specimen is sealed at its boundary, not in its pores, so a user who models it with permeability
0 gives the sand's own k for the drag.
"""
import math

import numpy as np


def coefficient(radii, solidFractions, conductivity, fluidDensity=1000.0, gravity=9.81):
    """beta [N s/m] per ball (module docstring) for ball *radii* [m], the *solidFractions* phi of their measurement
    spheres and the hydraulic *conductivity* k [m/s] (> 0; the drag of k = 0 is infinite: :func:`forces` takes
    its limit)."""
    if not conductivity > 0:
        raise ValueError(f"conductivity: must be > 0 [m/s], got {conductivity!r}")
    phi = np.clip(np.asarray(solidFractions, float), 1e-6, 1.0)
    n = 1.0 - phi
    volume = 4.0 / 3.0 * math.pi * np.asarray(radii, float) ** 3
    return n * n * fluidDensity * gravity * volume / (conductivity * phi)


def forces(relativeDisplacements, reach, measured, held, masses, beta):
    """The drag [N] per ball, held over the next interval *held* [s]: -m g w / T, T = *held*, w = relative
    displacement / *measured* (the last update's interval), g = min(1 - exp(-beta T / m), 1 / *reach*) (module
    docstring). *beta* None: k = 0, g = 1 / reach. Without both intervals (the first update), no drag."""
    d = np.asarray(relativeDisplacements, float).reshape(-1, 3)
    if not (measured > 0 and held > 0):
        return np.zeros_like(d)
    m = np.asarray(masses, float)
    cap = 1.0 / np.maximum(np.asarray(reach, float), 1.0)
    taken = cap if beta is None else np.minimum(-np.expm1(-np.asarray(beta, float) * held / m), cap)
    return -(m * taken / (measured * held))[:, None] * d
