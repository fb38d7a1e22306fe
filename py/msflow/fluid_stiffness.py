"""The pore fluid as a spring, on a ball and on a wall, and what that spring asks of the DEM step and of the
interval between fluid updates.

On a ball. Moving a ball by dx against its neighbours changes the volume of the measurement spheres it cuts
by about its cross-section pi r^2 dx, so their pressures by M pi r^2 dx / V_s (V_s = 4/3 pi rho^3, rho the
sphere's radius) and the force on the ball by that over its cross-section again: a spring of stiffness
k_f = M (pi r^2)^2 / V_s, M the fluid's stiffness against bulk strain (Ew for the paper's law, Ew / n for the
porosity law). Its frequency is omega_f = sqrt(k_f / m).

On a wall. In a closed cell, moving walls of total area A_s outward together by dx lowers the pressure by
M A_s dx / V, so a wall of area A_w feels k_w = M A_w A_s / V. A servo that does not count it overshoots.

The DEM step. Leapfrog is stable for dt < 2 / omega_max. A ball of stiffness K (its contacts' along the stiffest
axis, K_c = max over axes of sum kn n_axis^2, plus k_f) coupled to neighbours like it has omega_max^2 <= 2 K / m
(Gershgorin's bound: in a chain the neighbours move against it), so dt < sqrt(2 m / (K_c + k_f)) for every
ball: :func:`criticalStep`. For a ball of 6 contacts of stiffness kn and no fluid that is sqrt(m / kn), about
twice YADE's PWaveTimeStep, so a scene at a usual O.dt passes until the fluid is of the contacts' order.

The update interval. Between updates the pore forces are held (a zero-order hold), so the fluid's spring acts
with a mean delay of (k - 1) dt / 2 against forces that the contacts update every step. A delayed spring is a
negative dashpot: an oscillation grows at the rate sigma = omega_f^2 (k - 1) dt / 4, whatever the contacts
do. Two bounds follow (:func:`stableEvery`):

* stability of the held spring alone, k omega_f dt < 2 (with a safety factor 0.2, as before);
* the growth must stay below what YADE's local damping takes away: a damping d removes 4 d of an
  oscillator's energy per cycle, an amplitude decay rate d omega / pi, so with a margin of 4 for a ball held
  by the fluid alone (omega = omega_f, a rattler: the worst case), (k - 1) omega_f dt <= d / pi. Without
  damping (d = 0) nothing takes the energy away and k = 1: the pore forces are then updated with the contact
  forces, as leapfrog needs, and the coupled system conserves energy like the dry one.
"""
import math

import numpy as np


def ballStiffness(modulus, radii, sphereRadii):
    """k_f [N/m] of each ball: M (pi r^2)^2 / (4/3 pi rho^3) for the fluid stiffness *modulus* M [Pa]."""
    r, rho = np.asarray(radii, float), np.asarray(sphereRadii, float)
    return modulus * (math.pi * r**2) ** 2 / (4 / 3 * math.pi * rho**3)


def wallStiffness(modulus, area, servoedArea, volume):
    """k_w [N/m] of a closed cell's fluid (stiffness *modulus* [Pa], *volume* [m3]) on a wall of *area* [m2]
    when the servoed walls, of total *servoedArea* [m2], move together."""
    return modulus * area * servoedArea / volume


def criticalStep(masses, contactStiffness, fluidStiffness):
    """Largest stable leapfrog step [s], min over balls of sqrt(2 m / (K_c + k_f)) (inf without stiffness)."""
    m = np.asarray(masses, float)
    k = np.asarray(contactStiffness, float) + np.asarray(fluidStiffness, float)
    ok = (m > 0) & (k > 0)
    return float(np.min(np.sqrt(2 * m[ok] / k[ok]))) if ok.any() else math.inf


def stableEvery(masses, fluidStiffness, dt, damping, safety=0.2, cap=50):
    """DEM steps between fluid updates: the largest k with k omega_f dt <= 2 safety and (k - 1) omega_f dt <=
    damping / pi for every ball (module docstring), between 1 and *cap*."""
    m, k = np.asarray(masses, float), np.asarray(fluidStiffness, float)
    ok = m > 0
    if not ok.any() or dt <= 0:
        return 1
    x = float(np.sqrt(k[ok] / m[ok]).max()) * dt  # omega_f dt of the stiffest ball
    if x <= 0:
        return cap
    held = math.floor(2 * safety / x)
    damped = 1 + math.floor(max(damping, 0.0) / math.pi / x)
    return int(max(1, min(cap, held, damped)))
