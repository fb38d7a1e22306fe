"""Darcy's drag on a ball's motion relative to its neighbours (the engine's relativeDrag) in YADE: a rattler
of the paper's loose box, sent moving through its cage of held balls, slows as exp(-t / tau) with Darcy's
tau = m / beta, beta = n^2 rho_w g V / (k phi); without the drag it keeps its speed. The fluid's modulus is set
to 1 Pa, so the pore forces of its motion (the pressure's, not the drag) are a millionth of the paper's."""
import math

import numpy as np
import pytest
from yade import O, Vector3
from yade.wrapper import NewtonIntegrator

from engine_scene import add_engine, hold_rattlers, saved_loose_box

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")
K = 1e-3  # m/s


@pytest.fixture(scope="module")
def box():
    return saved_loose_box("msflow-drag-tests")


def moving_rattler(box, **engine):
    """The box loaded again, walls and every ball held but one rattler moving at 0.1 mm/s, no gravity, no damping;
    returns (the rattler's id, the engine)."""
    O.loadTmp("msflow-drag-tests")
    tsc = box.cell.controller()
    tsc.stressMask, tsc.goal1, tsc.goal2, tsc.goal3 = 0, 0.0, 0.0, 0.0
    rattlers = hold_rattlers(box)
    assert rattlers, "the loose box has rattlers"
    ball = rattlers[0]
    for i in box.ball_ids:
        O.bodies[i].state.blockedDOFs = "xyzXYZ"
        O.bodies[i].state.vel = O.bodies[i].state.angVel = (0, 0, 0)
    O.bodies[ball].state.blockedDOFs = ""
    O.bodies[ball].state.vel = Vector3(6e-5, -8e-5, 0.0)  # (it travels 0.04 um in tau: it touches nothing)
    newton = next(e for e in O.engines if isinstance(e, NewtonIntegrator))
    newton.gravity, newton.damping = (0, 0, 0), 0.0
    fluid = add_engine(mode="coupled", every=1, fluidModulus=1.0, **engine)
    O.run(2, True)  # (the first update measures no motion yet)
    return ball, fluid


def test_a_rattler_slows_as_darcys_drag_on_its_relative_motion_says(box):
    ball, fluid = moving_rattler(box, relativeDrag=True, dragPermeability=K)
    b = O.bodies[ball]
    phi = fluid.solidFraction(ball)
    volume = 4.0 / 3.0 * math.pi * b.shape.radius ** 3
    tau = b.state.mass * K * phi / ((1 - phi) ** 2 * 1000.0 * 9.81 * volume)
    steps = int(round(tau / O.dt))
    assert 20 < steps < 5000  # (resolved by the DEM step, and a short run)
    v0, t0 = b.state.vel.norm(), O.time
    for _ in range(steps):
        O.run(1, True)
        assert not any(i.isReal for i in b.intrs())  # (no contact takes part)
    ratio = b.state.vel.norm() / v0
    # held neighbours: the relative motion is the whole of its motion, and the drag takes it out exactly
    # (the pore forces of its motion at 1 Pa are what is left)
    assert ratio == pytest.approx(math.exp(-(O.time - t0) / tau), rel=1e-4)
    assert ratio < 0.5


def test_the_drag_takes_the_engines_permeability_unless_given_its_own(box):
    k = 3 * K
    ball, fluid = moving_rattler(box, relativeDrag=True, permeability=k)
    b = O.bodies[ball]
    v0 = b.state.vel.norm()
    O.run(20, True)
    phi = fluid.solidFraction(ball)
    tau = b.state.mass * k * phi / ((1 - phi) ** 2 * 1000.0 * 9.81 * 4.0 / 3.0 * math.pi * b.shape.radius ** 3)
    assert b.state.vel.norm() / v0 == pytest.approx(math.exp(-20 * O.dt / tau), rel=1e-3)


def test_without_the_drag_the_rattler_keeps_its_speed(box):
    ball, fluid = moving_rattler(box)
    v0 = O.bodies[ball].state.vel.norm()
    O.run(200, True)
    assert O.bodies[ball].state.vel.norm() == pytest.approx(v0, rel=1e-3)


def test_a_negative_drag_permeability_is_refused():
    from msflow import MeasurementSphereFlowEngine
    with pytest.raises(ValueError, match="dragPermeability"):
        MeasurementSphereFlowEngine(dragPermeability=-1.0)
