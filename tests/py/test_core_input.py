"""Bad input raises ValueError naming the argument, from the Python face and from the C++ layer beneath it."""
import numpy as np
import pytest

import msflow
from msflow import _core
from conftest import box_planes


def good_core(**kw):
    core = msflow.FluidCore(**kw)
    core.setBalls(np.zeros((2, 3)) + [[0, 0, 0], [0.01, 0, 0]], [0.005, 0.005])
    return core


@pytest.mark.parametrize("name,value", [
    ("fluidModulus", -1.0), ("fluidModulus", float("nan")), ("fluidModulus", float("inf")), ("fluidModulus", 0.0),
    ("permeability", -1e-3), ("permeability", float("nan")), ("fluidDensity", 0.0), ("gravity", -9.81),
    ("sphereFactor", 0.5), ("skin", -1.0), ("forceModel", "exact"), ("pressureLaw", "ideal"), ("darcy", "yes"),
    ("sphereRadius", "own"), ("sphereRadius", 2.0), ("darcyScheme", "crank-nicolson"), ("darcyScheme", True),
])
def test_bad_parameter_names_the_parameter(name, value):
    with pytest.raises(ValueError, match=name):
        msflow.FluidCore(**{name: value})


def test_bad_parameter_set_later_names_it_and_keeps_the_old_value():
    core = msflow.FluidCore()
    with pytest.raises(ValueError, match="permeability"):
        core.permeability = -1
    assert core.permeability == 1e-3


def test_unknown_parameter_is_refused():
    with pytest.raises(ValueError, match="fluidModulos"):
        msflow.FluidCore(fluidModulos=1e6)


@pytest.mark.parametrize("radii", [[0.005, float("nan")], [0.005, -0.005], [0.005, 0.0], [0.005, float("inf")]])
def test_bad_radii(radii):
    with pytest.raises(ValueError, match="radii"):
        msflow.FluidCore().setBalls([[0, 0, 0], [0.01, 0, 0]], radii)


def test_mismatched_lengths():
    core = msflow.FluidCore()
    with pytest.raises(ValueError, match="radii"):
        core.setBalls(np.zeros((3, 3)), [0.005, 0.005])
    core = good_core()
    with pytest.raises(ValueError, match="positions"):
        core.step(np.zeros((3, 3)), 1e-5)
    points, normals = box_planes([0, 0, 0], [1, 1, 1])
    with pytest.raises(ValueError, match="normals"):
        core.setWalls(planes=(points, normals[:5]))
    core.setWalls(planes=(points, normals))
    with pytest.raises(ValueError, match="wallPositions"):
        core.step(np.zeros((2, 3)), 1e-5, wallPositions=points[:4])
    with pytest.raises(ValueError, match="areas"):
        core.setWalls(planes=(points, normals), areas=[1.0])
    with pytest.raises(ValueError, match="pressures"):
        core.setPressures([1.0])


def test_non_finite_positions():
    with pytest.raises(ValueError, match="positions"):
        msflow.FluidCore().setBalls([[0, 0, float("nan")]], [0.005])
    core = good_core()
    with pytest.raises(ValueError, match="positions"):
        core.step([[0, 0, 0], [float("inf"), 0, 0]], 1e-5)


def test_zero_normal_and_degenerate_facet():
    core = good_core()
    with pytest.raises(ValueError, match="normal"):
        core.setWalls(planes=([[0, 0, 0]], [[0, 0, 0]]))
    with pytest.raises(ValueError, match="facet"):
        core.setWalls(facets=[[[0, 0, 0], [1, 0, 0], [2, 0, 0]]])


def test_bad_time_step():
    core = good_core()
    for dt in (-1e-5, float("nan"), "soon"):
        with pytest.raises(ValueError, match="dt"):
            core.step(np.array([[0, 0, 0], [0.01, 0, 0]]), dt)


def test_cpp_layer_refuses_bad_arrays_without_crashing():
    raw = _core.CoreImpl()
    with pytest.raises(ValueError, match="positions"):
        raw.setBalls(np.zeros((2, 3), dtype=np.float32), np.ones(2))
    with pytest.raises(ValueError, match="positions"):
        raw.setBalls(np.zeros((3, 2)), np.ones(3))
    with pytest.raises(ValueError, match="positions"):
        raw.setBalls(np.zeros((2, 6))[:, ::2], np.ones(2))
    with pytest.raises(ValueError, match="radii"):
        raw.setBalls(np.zeros((2, 3)), np.array([1.0, -1.0]))
    good = dict(_core.defaultParameters())
    with pytest.raises(ValueError, match="fluidModulus"):
        raw.setParameters(dict(good, fluidModulus=-1.0))
    with pytest.raises(ValueError, match="darcy: expected True or False"):
        raw.setParameters(dict(good, darcy=1))
    with pytest.raises(ValueError, match="forceModel: expected a string"):
        raw.setParameters(dict(good, forceModel=3))
    with pytest.raises(ValueError, match="skin: missing"):
        raw.setParameters({k: v for k, v in good.items() if k != "skin"})
    with pytest.raises(ValueError, match="unknown parameter"):
        raw.setParameters(dict(good, colour="red"))
    with pytest.raises(RuntimeError, match="step"):
        raw.criticalStep()
