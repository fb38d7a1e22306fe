"""The spectrum of the linearised fluid-skeleton system: the stability criterion of a coupled scene.

Near rest, the balls of a scene obey m x'' = -(K_c + K_f) x, less YADE's local damping, with K_c the contacts'
stiffness and K_f the pore fluid's (``FluidCore.fluidStiffnessProduct``: the undrained pressure term, which a
sealed or slowly drained scene has; Darcy drains the pressure modes and can only add damping). Each
eigenvalue lambda of m^-1 (K_c + K_f) is a mode exp(i s t), s = sqrt(lambda) = omega + i g, and three
conditions make the scene stable:

* the leapfrog step: dt < 2 / sqrt(max |lambda|) (:func:`criticalStep`);
* no real negative lambda: such a mode is pushed further by the fluid than the contacts hold it back, a static
  instability that no damping stops (:func:`negativeModes`);
* damping above every complex mode's need. K_f is symmetric only when the force on a ball is the transpose of
  the strain measure, as in the work model; the consistent seepage force -(V / phi) grad u is not, so lambda
  can be complex and the mode grows at g (flutter). YADE's local damping d takes about d omega / pi off an
  oscillation's amplitude rate (msflow.fluid_stiffness), so the mode is held when d > pi g / omega
  (:func:`dampingNeeded`).
"""
import math

import numpy as np


def contactMatrix(count, pairs, normals, kn, ks):
    """K_c (3 count, 3 count) [N/m] of ball-ball contacts (translations only: the balls' rotations are left
    free, which can only lower the eigenvalues): *pairs* (c, 2) of ball rows (-1 for a wall, which is held),
    *normals* (c, 3), *kn* and *ks* (c,) [N/m]."""
    K = np.zeros((3 * count, 3 * count))
    for (a, b), n, normal, shear in zip(np.asarray(pairs, int), np.asarray(normals, float), kn, ks):
        nn = np.outer(n, n)
        k = normal * nn + shear * (np.eye(3) - nn)
        for r in (a, b):
            if r >= 0:
                K[3 * r:3 * r + 3, 3 * r:3 * r + 3] += k
        if a >= 0 and b >= 0:
            K[3 * a:3 * a + 3, 3 * b:3 * b + 3] -= k
            K[3 * b:3 * b + 3, 3 * a:3 * a + 3] -= k
    return K


def fluidMatrix(product, count):
    """K_f (3 count, 3 count) [N/m], column by column from *product* (v (count, 3) -> K_f v)."""
    columns = []
    for j in range(3 * count):
        e = np.zeros(3 * count)
        e[j] = 1.0
        columns.append(np.asarray(product(e.reshape(count, 3)), float).reshape(-1))
    return np.array(columns).T


def eigenvalues(stiffness, masses):
    """The eigenvalues [1/s^2] of m^-1 K, on the similar matrix m^-1/2 K m^-1/2."""
    s = np.repeat(1 / np.sqrt(np.asarray(masses, float)), 3)
    return np.linalg.eigvals(s[:, None] * stiffness * s[None, :])


def criticalStep(lam):
    """2 / sqrt(max |lambda|) [s]: the largest stable leapfrog step."""
    top = float(np.abs(lam).max(initial=0.0))
    return 2 / math.sqrt(top) if top > 0 else math.inf


def realNegative(lam, tolerance=1e-9):
    """Which eigenvalues are real and negative (beyond *tolerance* x the largest |lambda|)."""
    top = float(np.abs(lam).max(initial=0.0))
    return (lam.real < -tolerance * top) & (np.abs(lam.imag) <= tolerance * top)


def negativeModes(lam, tolerance=1e-9):
    """How many eigenvalues are real and negative (beyond *tolerance* x the largest |lambda|)."""
    return int(np.sum(realNegative(lam, tolerance)))


def unheldModes(stiffness, masses, groups, damping=0.7, tolerance=1e-9):
    """The modes of m^-1 K that a local damping of *damping* does not hold, worst first: the real negative ones
    (need inf) and the flutter modes needing more (:func:`dampingNeeded`), one of each conjugate pair. Each a
    dict: lambda [1/s^2], need, and shares, the share of the mode's kinetic norm (sum over balls of m |x|^2)
    on the ball rows of each of *groups* (name -> rows): where in the scene it sits. Eigenvectors of the
    similar matrix m^-1/2 K m^-1/2, whose squared components are that norm's shares."""
    s = np.repeat(1 / np.sqrt(np.asarray(masses, float)), 3)
    lam, vectors = np.linalg.eig(s[:, None] * stiffness * s[None, :])
    need = np.where(realNegative(lam, tolerance), np.inf, dampingNeeded(lam))
    chosen = np.flatnonzero((need > damping) & (lam.imag >= -tolerance * float(np.abs(lam).max(initial=0.0))))
    masks = {}
    for name, rows in groups.items():
        masks[name] = np.zeros(len(masses), dtype=bool)
        masks[name][np.asarray(rows, dtype=int)] = True
    found = []
    for j in chosen[np.lexsort((lam.real[chosen], -need[chosen]))]:
        weight = (np.abs(vectors[:, j]) ** 2).reshape(-1, 3).sum(axis=1)
        found.append(dict(lam=complex(lam[j]), need=float(need[j]),
                          shares={name: float(weight[m].sum() / weight.sum()) for name, m in masks.items()}))
    return found


def dampingNeeded(lam):
    """pi g / omega for each mode (s = sqrt(lambda) = omega + i g): the local damping that holds it (0 for
    a real positive lambda, inf for a real negative one)."""
    s = np.sqrt(np.asarray(lam, complex))
    omega, growth = np.abs(s.real), np.abs(s.imag)
    with np.errstate(divide="ignore", invalid="ignore"):
        need = np.where(growth > 0, math.pi * growth / omega, 0.0)
    return np.where(np.isnan(need), np.inf, need)
