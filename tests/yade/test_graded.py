"""Graded packings (issue 11): a user's makeCloud(rRelFuzz) box, grown by TriaxialStressController and left
agitated, compressed undrained with permeability 0. Every sphere is then on its own (no Darcy exchange), so
the pressures show what each measurement sphere's strain reads, noise included.

Targets (issue 11), at rRelFuzz 0.3: the volume-weighted mean pressure (meanPressure()) within 2 % of Ew ev,
which the cell-volume constraint holds whatever the spheres' noise; and no sphere farther from Ew ev than
6.4 Ew ev, the spread the issue measured on an equal-ball box (the code before this change reached 30 Ew ev
on such a box; doc/method.md, section 9, which also gives what rRelFuzz 0.5 still reaches).

The grown box is no packing at rest (its contacts come and go: doc/method.md section 9), and the engine warns
of it. On a packing at rest rRelFuzz 0.3 misses the spread bound (doc/notes/graded-at-rest.md); this test
keeps the grown box's figures from regressing, it does not show the target met.
"""
import math
import warnings

import pytest
from yade import O

from msflow import MeasurementSphereFlowEngine, benchmark_scene, graded_scene

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")
TMP = "msflow-graded-tests"


@pytest.fixture(scope="module")
def box():
    ids = graded_scene.build(0.3, seed=1, side=0.04)
    O.saveTmp(TMP)
    return ids


# (coupled at every=5 was dropped to keep the suite short: with permeability 0 the interval only sizes the
# strain increments, which tests/yade/test_engine_box.py checks at every 1 and 5)
@pytest.mark.parametrize("kw", [dict(mode="auto"), dict(mode="undrained"), dict(mode="coupled", every=1)],
                         ids=["auto", "undrained", "coupled"])
def test_undrained_compression_of_a_graded_box_stays_near_ew_times_the_strain(box, kw):
    O.loadTmp(TMP)
    fluid = MeasurementSphereFlowEngine(permeability=0.0, verbose=False, **kw)
    ev = graded_scene.compress(fluid)
    s = graded_scene.summary(fluid, box, ev, fluid.fluidModulus)
    print(kw, s, fluid.diagnostics()["sparseSpheres"])
    assert s["mean"] == pytest.approx(1.0, abs=0.02)
    assert fluid.meanPressure() == pytest.approx(s["mean"] * s["expected"], rel=1e-12)
    assert s["spread"] < 6.4


@pytest.fixture(scope="module")
def box_at_rest():
    """A graded packing at rest (rRelFuzz 0.3, 300 balls): the core's relaxed packing consolidated to 20 kPa
    until the unbalanced force is below 0.01, then friction 0.6 (msflow.benchmark_scene)."""
    benchmark_scene.consolidatedBox(nBalls=300, seed=1, maxSeconds=math.inf, maxSteps=100000, rRelFuzz=0.3,
                                    start="relaxed")
    O.saveTmp(TMP + "-rest")
    return graded_scene.ball_ids()


def test_a_graded_packing_at_rest_is_a_packing_and_its_mean_pressure_is_ew_times_the_strain(box_at_rest):
    """The volume-weighted mean within 2 % of Ew ev on a packing the engine does not warn of. (The spread
    target is not asserted: on packings at rest it is missed, doc/notes/graded-at-rest.md.)"""
    O.loadTmp(TMP + "-rest")
    assert graded_scene.contacts_per_ball(box_at_rest) > 3
    fluid = MeasurementSphereFlowEngine(permeability=0.0, mode="undrained", verbose=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # no "not a packing" warning here
        ev = graded_scene.compress(fluid)
    s = graded_scene.summary(fluid, box_at_rest, ev, fluid.fluidModulus)
    print(s, fluid.diagnostics()["sparseSpheres"])
    assert s["mean"] == pytest.approx(1.0, abs=0.02)
    assert fluid.meanPressure() == pytest.approx(s["mean"] * s["expected"], rel=1e-12)
