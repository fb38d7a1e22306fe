"""auto's choice of model (msflow.drainage.pickMode): the cell's drainage number, and the grain scale's."""
import pytest

from msflow.drainage import drainageNumber, pickMode

KW = dict(permeability=1e-3, drained=False, closed=True, lumpedBelow=1.0, undrainedAbove=100.0)


def test_the_drainage_number_is_the_cells_drainage_time_over_the_time_of_one_percent_of_strain():
    # L = 0.1 m, c = 0.01 m^2/s: L^2/c = 1 s; at 0.1 /s, 1 % of strain takes 0.1 s
    assert drainageNumber(0.1, 0.01, 0.1) == pytest.approx(10.0)


def test_slow_drainage_seals_the_spheres_only_when_the_grain_scale_is_slow_too():
    # cell number 1e4; spheres 1/30 of the cell: grain number 1e4 / 900 = 11 > 1, no flow between neighbours
    assert pickMode(1e4, None, grainRatio=1 / 900, **KW)[0] == "undrained"
    # cell number 500, grain number 0.56: neighbours even out within the loading, the cell does not
    mode, why = pickMode(500.0, None, grainRatio=1 / 900, **KW)
    assert mode == "coupled" and "grain scale" in why
    # without the grain scale, as before
    assert pickMode(500.0, None, **KW)[0] == "undrained"
    # permeability 0 seals them whatever the numbers
    assert pickMode(500.0, None, grainRatio=1 / 900, **dict(KW, permeability=0.0))[0] == "undrained"


def test_the_grain_threshold_has_the_same_factor_2_hysteresis_as_the_cells():
    # grain number 1.5: a coupled run stays coupled (needs 2), an undrained one stays undrained (needs below 0.5)
    assert pickMode(1350.0, "coupled", grainRatio=1 / 900, **KW)[0] == "coupled"
    assert pickMode(1350.0, "undrained", grainRatio=1 / 900, **KW)[0] == "undrained"
    assert pickMode(2700.0, "coupled", grainRatio=1 / 900, **KW)[0] == "undrained"
    assert pickMode(400.0, "undrained", grainRatio=1 / 900, **KW)[0] == "coupled"
