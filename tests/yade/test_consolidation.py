"""The undamped one-dimensional consolidation of issue 12 (msflow.consolidation on msflow.oedometer_scene's
column): undamped, the engine fits the walls with their images, and the seepage force drains the column
without feeding the balls energy."""
import math

import pytest
from yade import O

from msflow import consolidation, oedometer_scene as scene
from msflow.paper import PAPER_FLUID_MODULUS

TMP = "consolidation-column"


@pytest.fixture(scope="module")
def modulus():
    tsc = scene.build(1000, 1)
    O.saveTmp(TMP)
    m = scene.constrainedModulus(tsc, 1e3)
    O.loadTmp(TMP)
    return m


def test_an_undamped_consolidation_drains_to_the_dry_settlement_without_a_surge(modulus):
    # Ew = M, NewtonIntegrator damping 0, the engine's defaults (undamped it chooses every update and wall
    # images), T_v 1 in 10,000 steps. With wallImages=False this run surged to 9.8 x the step, kept the bottom
    # at 0.72 u0 at T_v 1 and settled 1.9 x the dry step's: the seepage force's one-sided fits at the walls
    # fed the balls energy. With images, measured: pressures at most 1.24 x the step after T_v 0.01, the
    # bottom at 0.03 u0 by T_v 1, the settlement 0.97 x the dry step's (doc/method.md section 10).
    r = consolidation.run(modulus, modulus, 0.0, steps=10000, timeFactor=1.0, checks=(0.2, 1.0))
    print(f"\nundamped, wall images: bottom u/u0 {r['samples']}, peak {r['peak']:.3g} x the step, "
          f"settlement {r['settlement']:.3f} x the dry step's, every {r['every']}, {r['seconds']:.0f} s")
    assert r["error"] is None
    assert r["every"] == 1 and r["wallImages"]  # the engine's choice below damping 0.5
    assert r["peak"] < 1.5
    # Drained by T_v 1 (Terzaghi: 0.11 u0 there; the column drains faster, see doc/method.md section 10).
    assert abs(r["samples"][1.0]) < 0.15
    # The settlement of a drained column is the dry step's: an independent measure of M, within the dry
    # step's own creep (a few per cent).
    assert math.isclose(r["settlement"], 1.0, abs_tol=0.1)


def test_a_load_step_on_the_closed_column_goes_to_the_fluid_without_a_swing(modulus):
    # Every wall closed, no Darcy flow, the top on msflow's servo counting the walls' measured fluid springs:
    # undrained, the mean pressure settles at M_f / (M_f + M) x the step. Measured (scripts/stability_checks.py
    # --column): 0.94-0.95 of it, steady to 0.5 % over the second half; with the cell's spring M A^2 / V the same
    # step swung the pressures until the divergence guard stopped the run (a wall's own spring is several times
    # the cell's: tests/cpp/FluidSpringTest.cpp).
    O.loadTmp(TMP)
    r = consolidation.closedLoadStep(modulus, PAPER_FLUID_MODULUS, 6000)
    late = r["means"][len(r["means"]) // 2:]
    print(f"\nclosed column: mean u rise {r['means'][-1]:.0f} Pa (theory {r['theory']:.0f}), last half "
          f"{min(late):.0f} .. {max(late):.0f} Pa")
    assert r["stopped"] is None
    assert math.isclose(r["means"][-1], r["theory"], rel_tol=0.10)  # the dry M's creep against the quick step
    assert max(late) - min(late) < 0.03 * r["theory"]
    assert max(abs(e) for e in r["topErrors"][len(r["topErrors"]) // 2:]) < 0.01
