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

That k_f is only the diagonal of the fluid's stiffness matrix K_f. A sphere's strain reads its ~30 members at
once and its pressure pushes them all, so neighbours moving against each other load the fluid far more than
one ball alone: in the oedometer column of :mod:`msflow.oedometer_scene` the largest eigenvalue of m^-1 K_f is
about 8 x k_f / m (doc/method.md section 10, scripts/coupling_spectrum.py), and a closed column whose O.dt
passed the bound above was above its exact critical step. Once the core has stepped, :func:`largestEigenvalue` measures that eigenvalue on the core's
own linearised update (``FluidCore.fluidStiffnessProduct``), and :func:`coupledCriticalStep` bounds the step by
omega_max^2 <= max(2 K_c / m) + lambda_f: the two tops added, a bound for symmetric matrices (Weyl's
inequality; K_f is not quite symmetric), compared with the exact step by scripts/coupling_spectrum.py.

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


def cellPorosity(ballVolume, volume):
    """n = 1 - ball volume / cell volume, floored at 0.01 (a cell packed solid still holds some fluid): the porosity
    law's M = Ew / n for a closed cell, in the engine's checks and the cells' servo alike (the core's cell-volume
    constraint computes it the same way, pkg/CellVolumeConstraint.cpp)."""
    return max(1.0 - ballVolume / volume, 0.01)


def cellCoupling(modulus, volume):
    """M / V [Pa/m3]: how much the pressure of a closed cell's fluid (stiffness *modulus* [Pa], *volume* [m3])
    rises per m3 its walls take from it; 0 without a fluid or a volume. Wall w moved out by d_w changes the
    pressure by -(M / V) sum_j A_j d_j, so the fluid's stiffness matrix on the walls is (M / V) A_w A_j: the one
    definition behind the engine's servo check (:func:`wallStiffness`) and the cells' servo
    (:func:`msflow.wall_servo.displacements`)."""
    return modulus / volume if modulus > 0 and volume > 0 else 0.0


def wallStiffness(modulus, area, servoedArea, volume):
    """k_w [N/m] of a closed cell's fluid (stiffness *modulus* [Pa], *volume* [m3]) on a wall of *area* [m2]
    when the servoed walls, of total *servoedArea* [m2], move together: the row sum of :func:`cellCoupling`'s
    matrix over them."""
    return cellCoupling(modulus, volume) * area * servoedArea


def criticalStep(masses, contactStiffness, fluidStiffness):
    """Largest stable leapfrog step [s], min over balls of sqrt(2 m / (K_c + k_f)) (inf without stiffness)."""
    m = np.asarray(masses, float)
    k = np.asarray(contactStiffness, float) + np.asarray(fluidStiffness, float)
    ok = (m > 0) & (k > 0)
    return float(np.min(np.sqrt(2 * m[ok] / k[ok]))) if ok.any() else math.inf


def largestEigenvalue(product, masses, iterations=30, seed=1):
    """lambda_f [1/s^2], the largest modulus of an eigenvalue of m^-1 K_f, by power iteration on the similar
    matrix m^-1/2 K_f m^-1/2. *product* maps an (n, 3) displacement field v to K_f v [N] (the core's
    ``fluidStiffnessProduct``); *masses* (n,), all > 0. The iterate's growth ||A v|| / ||v|| after *iterations*
    products, from a seeded random start, from below: within 10 % of the dense eigenvalue, as
    tests/py/test_fluid_stiffness.py asserts (scripts/coupling_spectrum.py prints it for the oedometer
    column). 0 without balls or without a fluid."""
    m = np.asarray(masses, float)
    if not len(m):
        return 0.0
    if not np.all(m > 0):
        raise ValueError("masses: every ball's mass must be > 0")
    scale = 1 / np.sqrt(m)[:, None]
    v = np.random.default_rng(seed).standard_normal((len(m), 3))
    growth = 0.0
    for _ in range(iterations):
        norm = float(np.linalg.norm(v))
        if norm == 0:
            return 0.0
        v = v / norm
        v = scale * np.asarray(product(scale * v), float)
        growth = float(np.linalg.norm(v))
    return growth


def coupledCriticalStep(masses, contactStiffness, fluidEigenvalue):
    """Largest stable leapfrog step [s] with the fluid's measured eigenvalue *fluidEigenvalue* [1/s^2]
    (:func:`largestEigenvalue`): 2 / sqrt(max over balls of 2 K_c / m + lambda_f)."""
    m = np.asarray(masses, float)
    k = np.asarray(contactStiffness, float)
    ok = m > 0
    contacts = float(np.max(2 * k[ok] / m[ok], initial=0.0)) if ok.any() else 0.0
    total = contacts + max(float(fluidEigenvalue), 0.0)
    return 2 / math.sqrt(total) if total > 0 else math.inf


def stableEvery(masses, fluidStiffness, dt, damping, safety=0.2, cap=50):
    """DEM steps between fluid updates: the largest k with k omega_f dt <= 2 safety and (k - 1) omega_f dt <=
    damping / pi for every ball (module docstring), between 1 and *cap*. omega_f is the stiffest ball's own
    sqrt(k_f / m), not the measured collective one (:func:`largestEigenvalue`, sqrt(8.2) = 2.9 x higher in the
    oedometer column): with it the documents' interval at the paper's modulus would shrink by about that
    factor and every coupled figure would move; at the own spring's omega the damping still outweighs the
    held spring's delay by about 4 / 2.9 = 1.4 instead of 4 (doc/method.md section 10)."""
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
