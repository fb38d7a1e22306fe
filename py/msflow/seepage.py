"""Seepage under an imposed uniform compression: the fluid half of a consolidation, with an exact answer.

Every ball and the top wall of :mod:`msflow.oedometer_scene`'s column are moved affinely towards the fixed bottom
at a constant vertical strain rate r (their velocities imposed, so no force moves them); the top wall is drained,
the other walls closed. The skeleton's response is taken out of the problem: what is left is the fluid's storage,
its conductivity and the drained face, which is what a fluid engine computes. With the storage 1/M_f, the
conductivity k and the source r (compression per second), the excess pressure obeys

    (1/M_f) du/dt = (k / (rho_w g)) d2u/dz2 + r,    u = 0 at the drained face, du/dz = 0 at the closed one,

and, with c = k M_f / (rho_w g), T = c t / H^2 and the steady mean u_s = r rho_w g H^2 / (3 k),

    mean(u) / u_s = 1 - 6 sum_j exp(-M_j^2 T) / M_j^4,     M_j = pi (2 j + 1) / 2.

A Terzaghi run whose fluid passes this check and whose consolidation still departs from Terzaghi's owes the
difference to the skeleton's coupled response (doc/accuracy.md). :mod:`msflow.imposed_compression` runs it in
YADE.
"""
import math

import numpy as np

RHO_W, G = 1000.0, 9.81


def meanRatio(timeFactor, terms=200):
    """mean(u) / u_s at time factor *timeFactor* (module docstring): 0 at the start, 1 when steady."""
    return 1 - 6 * sum(math.exp(-m * m * timeFactor) / m**4 for m in (math.pi * (2 * j + 1) / 2 for j in range(terms)))


def steadyMean(rate, permeability, height):
    """The steady mean excess pressure u_s = r rho_w g H^2 / (3 k) [Pa] of a layer of *height* H [m] compressed
    at *rate* r [1/s] with permeability k [m/s], drained on one face."""
    return rate * RHO_W * G * height**2 / (3 * permeability)


def errors(history, window=(0.1, 2.0)):
    """From rows (T, mean(u) / u_s): *transient*, the largest |mean(u) / u_s - exact| over T in *window*, and
    *steady*, the last reading over the exact curve there, less 1 (near T 2 the run is within 0.7 % of steady: the
    steady mean's relative error)."""
    rows = np.array(history, dtype=float)
    if not len(rows):
        return dict(transient=math.nan, steady=math.nan)
    T, ratio = rows.T
    inside = (T >= window[0]) & (T <= window[1])
    exact = np.array([meanRatio(t) for t in T])
    return dict(transient=float(np.max(np.abs(ratio - exact)[inside])) if inside.any() else math.nan,
                steady=float(ratio[-1] / exact[-1] - 1))
