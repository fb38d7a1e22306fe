"""The core through its Python face: undrained compression, edge cases, the stop on non-finite results."""
import time

import numpy as np
import pytest

import msflow
from conftest import box_planes


def test_isotropic_compression_raises_pressure_by_modulus_times_strain(lattice_box):
    pos, r, lo, hi = lattice_box
    core = msflow.FluidCore(darcy=False)
    points, normals = box_planes(lo, hi)
    core.setBalls(pos, r)
    core.setWalls(planes=(points, normals))
    eps, centre = 2e-5, 0.5 * (lo + hi)
    core.step(centre + (1 - eps) * (pos - centre), 1e-5, centre + (1 - eps) * (points - centre))
    strain = 3 * np.log1p(-eps)  # every volume changes by (1 - eps)^3
    assert np.allclose(core.pressures(), -core.fluidModulus * strain, rtol=1e-8, atol=0)
    assert np.allclose(core.volumetricStrains(), strain, rtol=1e-8)


def test_uniform_pressure_loads_walls_with_u_times_area(lattice_box):
    pos, r, lo, hi = lattice_box
    core = msflow.FluidCore()
    points, normals = box_planes(lo, hi)
    core.setBalls(pos, r)
    core.setWalls(planes=(points, normals))
    core.setPressures(np.full(len(pos), 2e4))
    core.step(pos, 0.0)
    area = (hi - lo)[1] * (hi - lo)[2]
    assert np.allclose(np.linalg.norm(core.wallForces(), axis=1), 2e4 * area, rtol=0.05)
    assert np.allclose(core.wettedAreas(), area, rtol=1e-9)
    assert np.max(np.abs(core.ballForces())) < 1e-9


def test_no_balls_is_a_defined_no_op():
    core = msflow.FluidCore()
    core.setBalls(np.zeros((0, 3)), np.zeros(0))
    core.step(np.zeros((0, 3)), 1e-5)
    assert core.pressures().shape == (0,)
    assert core.ballForces().shape == (0, 3)
    assert core.diagnostics()["updates"] == 1


def test_lonely_ball_keeps_zero_strain_and_no_force():
    core = msflow.FluidCore()
    core.setBalls([[0, 0, 0], [1, 0, 0]], [0.005, 0.005])
    core.step([[1e-4, 0, 0], [1, 2e-4, 0]], 1e-5)
    assert np.all(core.volumetricIncrements() == 0)
    assert np.all(core.degenerate() == 1)
    assert np.all(core.ballForces() == 0)
    assert core.diagnostics()["degenerateSpheres"] == 2


def test_diverging_darcy_stops_with_a_message_naming_sphere_and_cause(lattice_box):
    pos, r, lo, hi = lattice_box
    core = msflow.FluidCore(substepping=False)
    core.setBalls(pos, r)
    core.setPressures(np.random.default_rng(3).uniform(0, 1e4, len(pos)))
    core.step(pos, 0.0)
    dt = 50 * core.criticalStep()
    with pytest.raises(FloatingPointError, match=r"measurement sphere \d+.*stability bound"):
        for _ in range(2000):
            core.exchange(dt)


def test_state_round_trip_reproduces_the_next_update(lattice_box):
    pos, r, lo, hi = lattice_box
    points, normals = box_planes(lo, hi)
    rng = np.random.default_rng(5)
    moves = [pos + rng.normal(0, 1e-5, pos.shape) * k for k in (1, 2)]

    def fresh():
        c = msflow.FluidCore()
        c.setBalls(pos, r)
        c.setWalls(planes=(points, normals))
        return c

    a = fresh()
    a.step(moves[0], 1e-5)
    b = fresh()
    b.setReference(a.referencePositions(), a.referenceWallPositions())
    b.setPressures(a.pressures())
    b.setVolumetricStrains(a.volumetricStrains())
    b.setDisorderRatio(a.disorderRatio())
    b.setCellVolume(a.cellVolume())  # the cell-volume constraint's state: without it b's next update only records it
    a.step(moves[1], 1e-5)
    b.step(moves[1], 1e-5)
    assert np.array_equal(a.pressures(), b.pressures())


def test_one_and_two_threads_give_the_same_pressures(lattice_box):
    pos, r, lo, hi = lattice_box
    points, normals = box_planes(lo, hi)
    rng = np.random.default_rng(9)
    moves = [pos + rng.normal(0, 1e-5, pos.shape) * k for k in range(1, 4)]
    results = []
    for threads in (1, 2):
        msflow._core.setThreads(threads)
        core = msflow.FluidCore()
        core.setBalls(pos, r)
        core.setWalls(planes=(points, normals), drained=[0, 0, 0, 0, 0, 1])
        for m in moves:
            core.step(m, 1e-4)
        results.append((core.pressures(), core.ballForces(), core.wallForces()))
    msflow._core.setThreads(2)
    for a, b in zip(*results):
        assert np.array_equal(a, b)


def test_an_update_in_the_background_gives_the_results_of_step(lattice_box):
    pos, r, lo, hi = lattice_box
    points, normals = box_planes(lo, hi)
    rng = np.random.default_rng(11)
    moves = [pos + rng.normal(0, 1e-5, pos.shape) * k for k in range(1, 4)]
    cores = [msflow.FluidCore() for _ in range(2)]
    for core in cores:
        core.setBalls(pos, r)
        core.setWalls(planes=(points, normals), drained=[0, 0, 0, 0, 0, 1])
    for m in moves:
        cores[0].step(m, 1e-4)
        cores[1].startStep(m, 1e-4)
        assert cores[1].pressures().shape == (len(pos),)  # any call waits for the update
    for name in ("pressures", "ballForces", "wallForces", "volumetricStrains"):
        assert np.array_equal(getattr(cores[0], name)(), getattr(cores[1], name)())


def test_a_failing_background_update_raises_once_at_the_next_call(lattice_box):
    pos, r, lo, hi = lattice_box
    core = msflow.FluidCore()
    core.setBalls(pos, r)
    bad = pos.copy()
    bad[7, 1] = np.nan  # past FluidCore.startStep's own check, as a caller of the binding could send
    msflow._core.CoreImpl.startStep(core, bad, np.zeros((0, 3)), 1e-5, 1)
    while core.stepRunning():  # the worker is done before the next call: its error still comes back
        time.sleep(0.001)
    with pytest.raises(ValueError, match="positions: entry 7 is not finite"):
        core.pressures()
    core.finishStep()  # raised once; the core is usable
    core.startStep(pos, 1e-5)
    assert np.all(np.isfinite(core.pressures()))


def test_sphere_radius_rules():
    """'packing': r + (f - 1) r_mean; 'ball': f r; equal radii give f r under both, to the last bit."""
    rng = np.random.default_rng(3)
    pos = rng.random((50, 3))
    r = 0.01 * (1 + 0.5 * (2 * rng.random(50) - 1))
    core = msflow.FluidCore(sphereFactor=2.5)
    core.setBalls(pos, r)
    assert np.allclose(core.sphereRadii(), r + 1.5 * r.mean(), rtol=1e-14)
    core.sphereRadius = "ball"
    assert np.array_equal(core.sphereRadii(), 2.5 * r)
    equal = np.full(50, 0.0123)
    for rule in ("packing", "ball"):
        core = msflow.FluidCore(sphereRadius=rule)
        core.setBalls(pos, equal)
        assert np.array_equal(core.sphereRadii(), 2.0 * equal)
