"""Terzaghi's one-dimensional consolidation: the analytic excess pore pressure of a layer drained on one face.

A layer of height H, drained at z = 0 and closed at z = H, takes a total stress step at t = 0 that the pore
fluid first carries as u0; the excess pressure then obeys du/dt = c_v d2u/dz2 with u(0, t) = 0 and
du/dz(H, t) = 0, c_v = k / (rho_w g m_v) and m_v the storage per unit pressure (1/M + n/Kf: the skeleton's
constrained compliance and the fluid's). With M_j = pi (2 j + 1) / 2 and the time factor T_v = c_v t / H^2:

    u / u0 = sum_j (2 / M_j) sin(M_j z / H) exp(-M_j^2 T_v)          (the series for the isochrone)
    mean(u) / u0 = sum_j (2 / M_j^2) exp(-M_j^2 T_v)

The series converge fast for T_v > 0.01; at T_v = 0 they are the step itself (Gibbs' wiggle at the drained face).
"""
import math


def _roots(terms):
    return (math.pi * (2 * j + 1) / 2 for j in range(terms))


def pressure(depth, timeFactor, terms=200):
    """u / u0 at *depth* z / H from the drained face (0) to the closed one (1), at time factor T_v."""
    return sum(2 / m * math.sin(m * depth) * math.exp(-m * m * timeFactor) for m in _roots(terms))


def meanPressure(timeFactor, terms=200):
    """Mean of u over the layer, over u0, at time factor T_v."""
    return sum(2 / m**2 * math.exp(-m * m * timeFactor) for m in _roots(terms))


def consolidationCoefficient(permeability, constrainedModulus, fluidStiffness, fluidDensity=1000.0, gravity=9.81):
    """c_v [m2/s] = k / (rho_w g (1/M + 1/M_f)): k [m/s] the hydraulic permeability, M [Pa] the skeleton's
    constrained modulus and M_f [Pa] the pore fluid's stiffness against bulk strain (Ew for the paper's law,
    Ew / n for the porosity law)."""
    return permeability / (fluidDensity * gravity * (1 / constrainedModulus + 1 / fluidStiffness))


def initialRatio(constrainedModulus, fluidStiffness):
    """u0 over the load step, the one-dimensional Skempton ratio M_f / (M_f + M): the share of an undrained
    step that the fluid takes when skeleton and fluid strain together."""
    return fluidStiffness / (fluidStiffness + constrainedModulus)


def slabPressure(top, bottom, timeFactor, terms=200):
    """Mean of u / u0 over the depths *top* .. *bottom* (z / H, 0 at the drained face) at time factor T_v."""
    width = bottom - top
    return sum(2 / m**2 * (math.cos(m * top) - math.cos(m * bottom)) / width * math.exp(-m * m * timeFactor)
               for m in _roots(terms))
