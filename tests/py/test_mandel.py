"""msflow.mandel: Mandel's centre pressure against the published overshoot, its limits and the elastic relations."""
import math

from msflow import mandel


def test_the_roots_solve_their_equation():
    nu, nuU = 0.2, 0.5
    for a in mandel.roots(nu, nuU, terms=20):
        assert abs(math.tan(a) - (1 - nu) / (nuU - nu) * a) < 1e-6 * max(1.0, a)


def test_the_centre_starts_at_p0_and_drains_to_zero():
    assert abs(mandel.centreRatio(1e-7, 0.2, 0.5, terms=2000) - 1) < 2e-3  # the series converges slowly at T -> 0
    assert mandel.centreRatio(8.0, 0.2, 0.5) < 1e-3  # the first root is near 1.2: exp(-1.2^2 x 8)


def test_the_overshoot_of_the_literature():
    # nu 0.2, nu_u 0.5: the centre peaks at about 1.107 p0 near T = 0.07 (issue 15, after Mandel 1953)
    value, at = mandel.peak(0.2, 0.5, upTo=0.3)
    assert abs(value - 1.107) < 2e-3 and abs(at - 0.07) < 0.01


def test_no_overshoot_without_coupling():
    # nu_u -> nu: the fluid takes nothing from the skeleton's stiffness, the overshoot vanishes
    value, _ = mandel.peak(0.2, 0.2001, upTo=0.3)
    assert value < 1.01


def test_plane_strain_step_gives_back_the_moduli():
    nu, e = 0.25, 3e6
    load = 1e3
    ey = load * (1 - nu * nu) / e
    ex = -load * nu * (1 + nu) / e
    got = mandel.elasticFromPlaneStrain(load, ey, ex)
    assert abs(got[0] - nu) < 1e-12 and abs(got[1] / e - 1) < 1e-12
    assert abs(got[2] - e / 2.5) < 1e-6 and abs(got[3] - e / 1.5) < 1e-6


def test_undrained_limits():
    g, k = 1e6, 2e6
    nuU, b = mandel.undrained(g, k, 1e12)
    assert abs(nuU - 0.5) < 1e-5 and abs(b - 1) < 1e-5
    nuU, b = mandel.undrained(g, k, 0.0)
    assert abs(nuU - (3 * k - 2 * g) / (2 * (3 * k + g))) < 1e-12 and b == 0.0
