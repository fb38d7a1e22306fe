"""Mandel's problem: the Mandel-Cryer effect, the two-way coupling that a pressure-only model misses.

A specimen of half-width a between rigid frictionless plates, in plane strain, takes a sudden constant load on
the plates; its lateral faces (x = +-a) keep their total stress and are drained. At once the fluid carries
p0 = B (1 + nu_u) / 3 x the load step everywhere. Drainage starts at the faces: the skeleton there softens, the
rigid plates shift load to the undrained core, and the pressure at the centre first rises above p0 before it
decays. With the roots alpha_n of tan(alpha) = (1 - nu) / (nu_u - nu) alpha and T = c t / a^2:

    p(0, t) / p0 = 2 sum_n sin(alpha_n) (1 - cos(alpha_n)) / (alpha_n - sin(alpha_n) cos(alpha_n)) exp(-alpha_n^2 T)

and the consolidation coefficient c = 2 kappa G (1 - nu) (nu_u - nu) / (alpha_B^2 (1 - 2 nu)^2 (1 - nu_u)) with the
mobility kappa = k / (rho_w g) and Biot's alpha_B = 1 (incompressible grains, as in both engines). For nu = 0.2
and nu_u = 0.5 the centre peaks at 1.107 p0 near T = 0.07.

The skeleton's drained nu and G come from a dry load step in the same set-up (:func:`elasticFromPlaneStrain`),
the undrained nu_u and B from them and the fluid's stiffness M_f (:func:`undrained`).
"""
import math


def _bisect(f, lo, hi, iterations=100):
    flo = f(lo)
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        if (f(mid) > 0) == (flo > 0):
            lo, flo = mid, f(mid)
        else:
            hi = mid
    return 0.5 * (lo + hi)


def roots(nu, nuU, terms=200):
    """The first *terms* positive roots of tan(alpha) = (1 - nu) / (nu_u - nu) alpha: one in (0, pi/2), then one in
    each (n pi, n pi + pi/2)."""
    slope = (1 - nu) / (nuU - nu)
    f = lambda a: math.tan(a) - slope * a  # noqa: E731
    eps = 1e-12
    return [_bisect(f, eps if n == 0 else n * math.pi + eps, n * math.pi + math.pi / 2 - eps) for n in range(terms)]


def centreRatio(timeFactor, nu, nuU, terms=200):
    """p(0, t) / p0 at the centre at time factor T = c t / a^2 (module docstring)."""
    return 2 * sum(math.sin(a) * (1 - math.cos(a)) / (a - math.sin(a) * math.cos(a)) * math.exp(-a * a * timeFactor)
                   for a in roots(nu, nuU, terms))


def peak(nu, nuU, upTo=1.0, points=2000):
    """(the largest centre ratio, the T at which it is reached), scanned over T in (0, *upTo*]."""
    ts = [upTo * (k + 1) / points for k in range(points)]
    values = [centreRatio(t, nu, nuU, terms=60) for t in ts]
    k = max(range(points), key=values.__getitem__)
    return values[k], ts[k]


def elasticFromPlaneStrain(load, axialStrain, lateralStrain):
    """(nu, E, G, K) [-, Pa, Pa, Pa] of an isotropic skeleton from a plane-strain step: *load* [Pa] on the plates,
    the lateral stress held, the third direction fixed, giving *axialStrain* (compression positive) and
    *lateralStrain* (extension negative). Then -e_x / e_y = nu / (1 - nu) and e_y = load (1 - nu^2) / E."""
    r = -lateralStrain / axialStrain
    nu = r / (1 + r)
    e = load * (1 - nu * nu) / axialStrain
    return nu, e, e / (2 * (1 + nu)), e / (3 * (1 - 2 * nu))


def undrained(g, k, fluidStiffness):
    """(nu_u, B) of a skeleton of shear modulus *g* and bulk modulus *k* [Pa] whose pores hold a fluid of stiffness
    M_f [Pa] against bulk strain (incompressible grains): K_u = K + M_f, B = M_f / K_u."""
    ku = k + fluidStiffness
    return (3 * ku - 2 * g) / (2 * (3 * ku + g)), fluidStiffness / ku


def coefficient(mobility, g, nu, nuU):
    """c [m2/s] of the module docstring, *mobility* kappa = k / (rho_w g) [m2/(Pa s)], *g* the shear modulus [Pa]."""
    return 2 * mobility * g * (1 - nu) * (nuU - nu) / ((1 - 2 * nu) ** 2 * (1 - nuU))


def initialPressure(load, b, nuU):
    """p0 = B (1 + nu_u) / 3 x *load* [Pa]: the pressure the fluid takes at once."""
    return b * (1 + nuU) / 3 * load
