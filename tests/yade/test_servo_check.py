"""The engine stops, with a message saying what to do, before a TriaxialStressController that ignores the
fluid's stiffness starts swinging its walls (msflow.servo_check)."""
import pytest
from yade import O

from engine_scene import add_engine
from msflow import servo_check
from msflow.benchmark_scene import consolidatedBox, startShear
from msflow.paper import PAPER_FLUID_MODULUS

EW = PAPER_FLUID_MODULUS


@pytest.fixture(scope="module")
def box():
    triax, n = consolidatedBox(300, seed=3, maxSeconds=30)
    startShear(triax)
    O.saveTmp("servo-check")
    return n


@pytest.fixture
def triax(box):
    O.loadTmp("servo-check")
    return [e for e in O.engines if e.label == "triax"][0]


def by_hand(triax, modulus):
    """k_f / k_c of the worst side wall from the controller's own box sizes and a pass over all contacts."""
    w, h, d = triax.width, triax.height, triax.depth
    sides = {triax.wall_left_id: h * d, triax.wall_right_id: h * d, triax.wall_back_id: w * h, triax.wall_front_id: w * h}
    total = sum(sides.values())
    kc = dict.fromkeys(sides, 0.0)
    for i in O.interactions:
        if i.isReal and i.phys.normalForce.norm() > 0:
            for body in (i.id1, i.id2):
                if body in kc:
                    kc[body] += i.phys.kn
    return max(modulus * a * total / (w * h * d) / kc[wall] for wall, a in sides.items())


def test_the_ratio_is_the_fluid_spring_of_the_servoed_walls_over_their_contacts(triax):
    assert sorted(servo_check.servoedWalls(triax)) == sorted([triax.wall_left_id, triax.wall_right_id,
                                                              triax.wall_back_id, triax.wall_front_id])
    fluid = add_engine(fluidModulus=EW)
    O.run(1, True)
    balls, wallPos = fluid._bodies.gather()
    areas, _, volume = fluid._core.cellGeometry(wallPos, balls.mean(axis=0))
    ratio = servo_check.worstRatio(fluid._bodies.coreWallIds(), areas, volume, EW)[0]
    # the engine's walls are the faces of the same box the controller measures (thickness 0)
    assert ratio == pytest.approx(by_hand(triax, EW), rel=1e-6)


def test_the_paper_fluid_runs_and_a_stiff_one_stops_with_a_clear_error(triax):
    limit_modulus = EW * servo_check.DEFAULT_LIMIT / by_hand(triax, EW)
    fluid = add_engine(fluidModulus=1.5 * limit_modulus)
    with pytest.raises(RuntimeError):
        O.run(1, True)
    message = str(fluid.lastError)
    assert "servoLimit" in message and "fluidModulus" in message and "triax" in message
    assert fluid.updates == 0  # stopped before it wrote any force into the scene
    with pytest.raises(RuntimeError):  # and again when resumed (YADE first finishes the interrupted step)
        O.run(2, True)
    assert fluid.updates == 0
    O.loadTmp("servo-check")
    fluid = add_engine(fluidModulus=0.5 * limit_modulus)
    O.run(20, True)
    assert fluid.updates > 0 and fluid.lastError is None


def test_servo_limit_zero_runs_anyway_and_a_negative_one_is_refused(triax):
    fluid = add_engine(fluidModulus=100 * EW, servoLimit=0.0)
    O.run(1, True)
    assert fluid.updates == 1
    with pytest.raises(ValueError, match="servoLimit"):
        fluid.servoLimit = -1.0
