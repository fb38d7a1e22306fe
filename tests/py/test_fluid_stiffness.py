"""The fluid's spring against leapfrog (msflow.fluid_stiffness): the update interval's bounds and the critical
DEM step, checked on oscillators integrated as YADE integrates them (leapfrog, local damping)."""
import math

import numpy as np
import pytest

from msflow import coupling_spectrum, fluid_stiffness as fs


def held_oscillator(every, damping, kc=0.0, kf=1.0, m=1.0, dt=0.002, periods=40):
    """A ball on a contact spring kc (updated every step) and a fluid spring kf whose force is held for *every*
    steps, with YADE's local damping; returns the amplitude's growth rate [1/s] fitted over *periods* periods."""
    omega = math.sqrt((kc + kf) / m)
    steps = int(periods * 2 * math.pi / omega / dt)
    x, v, held = 1.0, 0.0, 0.0
    peaks, t = [], []
    for n in range(steps):
        if n % every == 0:
            held = -kf * x
        f = -kc * x + held
        f *= 1 - damping * math.copysign(1.0, f * v) if f * v != 0 else 1.0
        v += f / m * dt
        x += v * dt
        peaks.append(abs(x))
        t.append(n * dt)
    window = int(2 * math.pi / omega / dt)
    top = [max(peaks[i:i + window]) for i in range(0, steps - window, window)]
    return float(np.polyfit(np.arange(len(top)) * window * dt, np.log(top), 1)[0])


def test_a_held_spring_grows_at_the_rate_its_delay_gives():
    # sigma = omega_f^2 (k - 1) dt / 4: a delay of (k - 1) dt / 2 on a spring is a negative dashpot.
    dt = 0.002
    for every in (1, 5, 20):
        expected = (every - 1) * dt / 4
        assert held_oscillator(every, 0.0, dt=dt) == pytest.approx(expected, abs=0.1 * expected + 1e-4)


def test_the_chosen_interval_is_outweighed_by_the_damping():
    dt = 0.002
    for damping in (0.0, 0.05, 0.2, 0.7):
        every = fs.stableEvery([1.0], [1.0], dt, damping, cap=1000)
        assert every == 1 + math.floor(damping / math.pi / dt) or every == math.floor(0.4 / dt)
        assert held_oscillator(every, damping, dt=dt) <= 1e-4  # no growth: the damping wins
        if 0 < damping < 0.5:  # by the margin of 4: at 5 x the interval the delay wins (at 0.7 the held
            assert held_oscillator(3 * every, damping, dt=dt) < 0  # spring's own bound caps the interval first)
            assert held_oscillator(5 * every, damping, dt=dt) > 0


def test_without_damping_the_interval_is_one_step():
    assert fs.stableEvery([1e-3, 2e-3], [1e4, 1e4], 1e-6, 0.0) == 1


def test_the_critical_step_of_a_chain_is_gershgorins():
    # A periodic chain of equal masses and springs k: each ball has K = 2k, and leapfrog is stable below
    # 2 / omega_max = sqrt(m / k) exactly, the bound sqrt(2 m / K).
    n, m, k = 32, 1.0, 1.0
    crit = fs.criticalStep([m] * n, [2 * k] * n, [0.0] * n)
    assert crit == pytest.approx(math.sqrt(m / k))

    def grows(dt):
        x = np.random.default_rng(1).uniform(-1, 1, n)
        v = np.zeros(n)
        for _ in range(4000):
            v += dt * k * (np.roll(x, 1) + np.roll(x, -1) - 2 * x) / m
            x += dt * v
        return not np.all(np.abs(x) < 100)  # (NaN once it overflowed)

    assert not grows(0.99 * crit) and grows(1.01 * crit)
    # the fluid's spring adds to the contacts'
    assert fs.criticalStep([m], [2 * k], [2 * k]) == pytest.approx(math.sqrt(m / (2 * k)))


def test_the_ball_spring_is_the_modulus_times_the_area_squared_over_the_sphere():
    r, rho, modulus = 0.005, 0.01, 1e7
    assert fs.ballStiffness(modulus, [r], [rho])[0] == pytest.approx(modulus * (math.pi * r * r) ** 2 / (4 / 3 * math.pi * rho**3))
    assert fs.wallStiffness(2e6, 0.01, 0.04, 0.001) == pytest.approx(2e6 * 0.01 * 0.04 / 0.001)


def resting_core(forceModel, n=160, seed=5):
    """A core on a relaxed packing in its box, stepped once at rest (no Darcy: the undrained spring alone)."""
    from msflow import FluidCore, _core
    from conftest import box_planes
    r = 0.005
    side = (n * 4 / 3 * math.pi * r**3 / 0.55) ** (1 / 3)
    pos, radii, _ = _core.relaxedPacking(n, np.zeros(3), np.full(3, side), r, 0.0, seed, 300)
    core = FluidCore(fluidModulus=1e8, permeability=0.0, darcy=False, pressureLaw="porosity", wallImages=True,
                     forceModel=forceModel)
    core.setBalls(pos, radii)
    core.setWalls(planes=box_planes(np.zeros(3), np.full(3, side)))
    core.step(pos, 0.0)
    return core, 2650 * 4 / 3 * math.pi * np.asarray(radii) ** 3, np.asarray(radii)


def dense_stiffness(core):
    return coupling_spectrum.fluidMatrix(core.fluidStiffnessProduct, core.ballCount())


@pytest.mark.parametrize("model", ["consistent", "work"])
def test_the_measured_eigenvalue_is_the_dense_ones_and_far_above_one_balls_spring(model):
    core, masses, radii = resting_core(model)
    dense = float(np.abs(coupling_spectrum.eigenvalues(dense_stiffness(core), masses)).max())
    lam = fs.largestEigenvalue(core.fluidStiffnessProduct, masses)
    assert 0.9 * dense <= lam <= 1.001 * dense  # power iteration approaches it from below
    own = fs.ballStiffness(1e8 / (1 - core.solidFractions()), radii, core.sphereRadii()) / masses
    assert lam > 3 * own.max()  # why the measured eigenvalue, not each ball's own spring, bounds the step


def test_leapfrog_on_the_fluids_spring_is_stable_below_the_coupled_critical_step_only():
    # The work model's spring is symmetric (no flutter): leapfrog on m x'' = -K_f x, integrated with the
    # dense operator, is bounded just below coupledCriticalStep and blows up just above it.
    core, masses, _ = resting_core("work")
    K = dense_stiffness(core)
    m = np.repeat(masses, 3)
    crit = fs.coupledCriticalStep(masses, np.zeros(len(masses)), fs.largestEigenvalue(core.fluidStiffnessProduct, masses))

    def grows(dt):
        x = np.random.default_rng(2).standard_normal(len(m))
        v = np.zeros(len(m))
        for _ in range(3000):
            v -= dt * (K @ x) / m
            x += dt * v
        return not np.all(np.abs(x) < 100)

    assert not grows(0.95 * crit) and grows(1.1 * crit)
