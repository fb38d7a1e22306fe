"""What the scene needs: the drainage number that decides the engine's mode (the update interval is in
:mod:`msflow.fluid_stiffness`)."""
import math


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


def pickMode(number, current, permeability, drained, closed, lumpedBelow, undrainedAbove, grainRatio=None):
    """(mode, reason) for 'auto'. A mode in use is kept until the number is a factor 2 past a threshold.

    *grainRatio* = (rho / L)^2, the measurement sphere's radius over the cell's extent: the cell's drainage
    number times it is the grain scale's, rho^2 / c over the loading time. ``undrained`` seals every sphere,
    which is right only when that one is above 1 too; below it, neighbouring spheres even out their
    pressures within the loading time although the cell does not drain, and ``coupled`` resolves that.
    """
    if permeability <= 0:
        return "undrained", "permeability 0: no fluid moves"
    if drained:
        return "coupled", "drained walls: the pressure field between them matters"
    margin = 2.0
    keep = margin if current == "coupled" else 1 / margin if current == "undrained" else 1
    high = undrainedAbove * keep
    low = lumpedBelow * (1 / margin if current == "coupled" else margin if current == "lumped" else 1)
    if number > high and grainRatio is not None and number * grainRatio <= keep:
        return "coupled", (f"drainage number {number:.3g} > {undrainedAbove:g}, but {number * grainRatio:.3g} at the "
                           "grain scale: neighbouring spheres even out within the loading time")
    if number > high:
        return "undrained", f"drainage number {number:.3g} > {undrainedAbove:g}: no time for flow between spheres"
    if number < low:
        if closed:
            return "lumped", f"drainage number {number:.3g} < {lumpedBelow:g}: pressure evens out far faster than the load changes"
        return "coupled", f"drainage number {number:.3g} is low, but the walls do not close a cell (lumped needs one)"
    return "coupled", f"drainage number {number:.3g}: flow and loading share a time scale"

