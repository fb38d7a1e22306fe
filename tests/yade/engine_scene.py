"""What the engine tests share: putting the engine into a scene, and an isotropic load step."""
import pytest
from yade import O
from yade.wrapper import NewtonIntegrator

from msflow import MeasurementSphereFlowEngine, engine_list, specimen


def saved_loose_box(tmp):
    """The paper's loose specimen in the box cell (185 balls, seed 1), kept in memory as *tmp* for O.loadTmp."""
    spec = specimen.prepare("box", "loose", seed=1)
    O.saveTmp(tmp)
    return spec


def loose_box_fixtures(tmp):
    """The fixtures *box* (saved_loose_box once per module) and *scene* (that box loaded again for each test), for
    a test module to bind as ``box, scene = loose_box_fixtures(TMP)``."""
    @pytest.fixture(scope="module")
    def box():
        return saved_loose_box(tmp)

    @pytest.fixture
    def scene(box):
        O.loadTmp(tmp)
        return box

    return box, scene


def add_engine(**kw):
    """The engine goes between the interactions and NewtonIntegrator, like YADE's FlowEngine."""
    return engine_list.insert_before(MeasurementSphereFlowEngine(label="fluid", verbose=False, **kw), NewtonIntegrator)


def isotropic_step(cell, fluid_kw=None, dsig=2000.0, steps=30000):
    """Raise the total stress on all six walls by dsig; return the box's volumetric strain and the mean u."""
    tsc = cell.controller()
    fluid = add_engine(**fluid_kw) if fluid_kw is not None else None
    O.run(1, True)
    v0 = cell.volume()
    tsc.goal1 = tsc.goal2 = tsc.goal3 = tsc.goal1 - dsig
    O.run(steps, True)
    return (v0 - cell.volume()) / v0, fluid.meanPressure() if fluid else 0.0


def hold_rattlers(spec):
    """Hold still the balls that touch nothing. They carry no load, but free they make a load step on a loose
    box path-dependent: their impacts set off collapses of the skeleton even dry, and with the fluid they
    feed the pressure noise until the skeleton creeps (doc/method.md, sections 7 and 8)."""
    rattlers = [i for i in spec.ball_ids if not any(j.isReal for j in O.bodies[i].intrs())]
    for i in rattlers:
        O.bodies[i].state.blockedDOFs = "xyzXYZ"
        O.bodies[i].state.vel = O.bodies[i].state.angVel = (0, 0, 0)
    return rattlers
