"""What the scene needs: the drainage number that decides the engine's mode, and the update interval."""
import math

import numpy as np


def drainageNumber(extent, consolidationCoefficient, strainRate):
    """Drainage time over loading time: (L^2 / c) / (0.01 / strain rate).

    L^2/c is the time pressures take to even out over the cell (L its largest extent, c = k Ew/(rho_w g));
    0.01 / rate is the time the walls take to strain the cell by 1%. Much below 1, the pressure is uniform
    while the skeleton deforms (one lumped pressure suffices); much above 1, no fluid moves (undrained).
    """
    if strainRate <= 0 or extent <= 0:
        return 0.0
    if consolidationCoefficient <= 0:
        return math.inf
    return extent**2 / consolidationCoefficient * strainRate / 0.01


def pickMode(number, current, permeability, drained, closed, lumpedBelow, undrainedAbove):
    """(mode, reason) for 'auto'. A mode in use is kept until the number is a factor 2 past a threshold."""
    if permeability <= 0:
        return "undrained", "permeability 0: no fluid moves"
    if drained:
        return "coupled", "drained walls: the pressure field between them matters"
    margin = 2.0
    high = undrainedAbove * (margin if current == "coupled" else 1 / margin if current == "undrained" else 1)
    low = lumpedBelow * (1 / margin if current == "coupled" else margin if current == "lumped" else 1)
    if number > high:
        return "undrained", f"drainage number {number:.3g} > {undrainedAbove:g}: no time for flow between spheres"
    if number < low:
        if closed:
            return "lumped", f"drainage number {number:.3g} < {lumpedBelow:g}: pressure evens out far faster than the load changes"
        return "coupled", f"drainage number {number:.3g} is low, but the walls do not close a cell (lumped needs one)"
    return "coupled", f"drainage number {number:.3g}: flow and loading share a time scale"


def stableEvery(radii, masses, fluidModulus, sphereRadii, dt, safety=0.2, cap=50):
    """DEM steps between fluid updates: the pore fluid acts on a ball like a spring of stiffness
    k_f ~ Ew (pi r^2)^2 / V_sphere (V_sphere = 4/3 pi rho^3, rho the ball's measurement-sphere radius);
    updating it every k steps integrates that spring explicitly with step k dt, stable below 2 / omega
    (omega^2 = k_f / m). Returns ``safety`` x that, between 1 and ``cap``."""
    radii, masses = np.asarray(radii, float), np.asarray(masses, float)
    ok = masses > 0
    if not ok.any() or dt <= 0:
        return 1
    r, m, rho = radii[ok], masses[ok], np.asarray(sphereRadii, float)[ok]
    stiffness = fluidModulus * (math.pi * r**2) ** 2 / (4 / 3 * math.pi * rho**3)
    omega = float(np.sqrt(stiffness / m).max())
    return int(max(1, min(cap, math.floor(safety * 2 / (omega * dt)))))
