"""The engine's parts that need no YADE scene: the lumped model and auto's judgement, on a core's box."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

import msflow
from conftest import box_planes
from msflow.drainage import drainageNumber
from msflow.lumped import LumpedCell
from msflow.mode_choice import ModeChoice, closesCell


def box_core(lattice_box, walls=6):
    pos, r, lo, hi = lattice_box
    points, normals = box_planes(lo, hi)
    core = msflow.FluidCore()
    core.setBalls(pos, r)
    core.setWalls(planes=(points[:walls], normals[:walls]))
    return core, pos, points[:walls].copy(), hi


def test_the_lumped_pressure_is_ew_times_the_cells_compression_and_loads_the_walls(lattice_box):
    core, pos, walls, hi = box_core(lattice_box)
    cell, ew = LumpedCell(), 1e6
    interior = pos.mean(axis=0)
    assert cell.pressure is None
    first = cell.wallForces(core, walls, interior, lambda volume: ew, initial=50.0)
    assert cell.pressure == 50.0 and np.allclose(first[5], [0, 0, 50.0 * hi[0] * hi[1]])
    walls[5, 2] -= 0.01 * hi[2]  # the top moves in by 1 % of the height: dV/V = -0.01
    forces = cell.wallForces(core, walls, interior, lambda volume: ew)
    u = 50.0 + ew * 0.01
    assert cell.pressure == pytest.approx(u, rel=1e-12)
    # u x area on each wall, outwards: the top is pushed up, the -x wall towards -x
    assert forces[5] == pytest.approx([0, 0, u * hi[0] * hi[1]], rel=1e-12)
    assert forces[0] == pytest.approx([-u * hi[1] * 0.99 * hi[2], 0, 0], rel=1e-12)
    cell.set(7.0)
    assert cell.state == {"u": 7.0, "vapour": 0.0, "volume": pytest.approx(0.99 * np.prod(hi))}
    walls[5, 2] = math.nan
    with pytest.raises((FloatingPointError, ValueError)):
        cell.wallForces(core, walls, interior, lambda volume: ew)


def test_a_lumped_cell_cavitates_at_its_floor_and_keeps_the_vapour(lattice_box):
    core, pos, walls, hi = box_core(lattice_box)
    cell, ew, floor = LumpedCell(), 1e6, -5e3
    interior = pos.mean(axis=0)
    cell.wallForces(core, walls, interior, lambda volume: ew, floor=floor)
    top = walls[5, 2]
    walls[5, 2] = top + 0.01 * hi[2]  # dV/V = +0.01: the free fluid would be at -1e4 Pa
    forces = cell.wallForces(core, walls, interior, lambda volume: ew, floor=floor)
    assert cell.pressure == floor and cell.vapour == pytest.approx(5e3, rel=1e-9)
    assert forces[5] == pytest.approx([0, 0, floor * hi[0] * hi[1]], rel=1e-12)  # the suction pulls the top in
    walls[5, 2] = top + 0.007 * hi[2]  # back by 0.3 %: the vapour takes it all
    cell.wallForces(core, walls, interior, lambda volume: ew, floor=floor)
    assert cell.pressure == floor and cell.vapour == pytest.approx(5e3 - ew * 0.003 / 1.01, rel=1e-9)
    walls[5, 2] = top  # back to the start: the fluid is where the same increments take a fluid with no floor
    cell.wallForces(core, walls, interior, lambda volume: ew, floor=floor)
    free = -ew * (0.01 + (1.007 - 1.01) / 1.01 + (1.0 - 1.007) / 1.007)
    assert cell.vapour == 0.0 and cell.pressure == pytest.approx(free, rel=1e-9)


def settings(**kw):
    base = dict(permeability=1e-3, fluidModulus=6.3e6, fluidDensity=1000.0, gravity=9.81, drainedWalls=[],
                lumpedBelow=0.1, undrainedAbove=10.0)
    base.update(kw)
    return SimpleNamespace(**base)


def test_auto_reads_the_topology_at_a_scan_and_the_loading_rate_at_each_judgement(lattice_box):
    core, pos, walls, hi = box_core(lattice_box)
    centre = pos.mean(axis=0)
    assert closesCell(core, centre, walls) and not closesCell(box_core(lattice_box, walls=5)[0], centre, walls[:5])
    choice = ModeChoice()
    choice.scanned(core, pos.mean(axis=0), walls)
    assert choice.closed and choice.meanSphereRadius == pytest.approx(float(np.mean(core.sphereRadii())))
    s = settings()
    mode, _ = choice.judge(s, None, pos, walls, 0.0)  # no earlier walls: a standing cell
    assert choice.drainage == 0.0 and mode == "lumped"
    moved = walls.copy()
    moved[5, 2] -= 1e-4  # in 1 ms: a strain rate of 1e-4 / 1e-3 / extent
    mode, why = choice.judge(s, "lumped", pos, moved, 1e-3)
    extent = float(np.ptp(pos, axis=0).max())
    c = s.permeability * s.fluidModulus / (s.fluidDensity * s.gravity)
    assert choice.drainage == pytest.approx(drainageNumber(extent, c, 1e-4 / 1e-3 / extent))
    assert np.array_equal(choice.previousWalls, moved)
    tight = settings(permeability=1e-9)
    moved2 = moved.copy()
    moved2[5, 2] -= 1e-4
    # drainage number ~1e6 and still ~1e4 at the grain scale: no fluid moves even between neighbours
    assert choice.judge(tight, "coupled", pos, moved2, 1e-3)[0] == "undrained"
    assert choice.judge(settings(permeability=0.0), "coupled", pos, moved2, 1e-3)[0] == "undrained"


def test_the_cavitation_pair_is_checked_once_for_the_engine_and_the_scripts():
    from msflow.engine_attributes import minimumPressure
    from msflow.triaxial_options import check_fluid
    assert minimumPressure(None, None) == -math.inf
    assert minimumPressure(0.0, 101.3e3) == pytest.approx(-101.3e3)
    for bad in ((float("nan"), 101.3e3), (-1.0, 101.3e3), (0.0, float("inf")), (2e5, 1e5), (0.0, None)):
        with pytest.raises(ValueError, match="cavitationPressure|backPressure"):
            minimumPressure(*bad)
        with pytest.raises(ValueError, match="--cavitation-pressure|--back-pressure") as err:
            check_fluid(SimpleNamespace(cavitation_pressure=bad[0], back_pressure=bad[1]))
        assert "cavitationPressure" not in str(err.value) and "backPressure" not in str(err.value)
    check_fluid(SimpleNamespace(cavitation_pressure=None, back_pressure=None))


def test_the_triaxial_and_cyclic_scripts_engine_pairs_are_checked_before_the_specimen_is_made():
    from msflow.triaxial_options import check_fluid

    def args(*pairs):
        return SimpleNamespace(cavitation_pressure=None, back_pressure=None, engine=list(pairs))
    a = args("relativeDrag=True", "dragPermeability=1e-4")
    check_fluid(a)
    assert a.engine_extra == dict(relativeDrag=True, dragPermeability=1e-4)
    check_fluid(SimpleNamespace(cavitation_pressure=None, back_pressure=None))  # a caller without --engine
    for pairs, message in ((["relativDrag=True"], "no such attribute.*relativeDrag"),
                           (["permeability=1e-2"], "give --permeability"), (["label='x'"], "name the engine"),
                           (["relativeDrag=3"], "True or False"), (["dragPermeability=-1.0"], "dragPermeability"),
                           (["relativeDrag"], "NAME=VALUE")):
        with pytest.raises(ValueError, match=message):
            check_fluid(args(*pairs))


def test_a_scripts_engine_options_are_python_literals_by_name():
    from msflow import engine_attributes
    assert engine_attributes.fromOptions(["drainedGap=True", "forceModel='work'", "every=5"]) == dict(
        drainedGap=True, forceModel="work", every=5)
    # a choice also takes its bare word, as the shell passes it unquoted, and the table's check still applies
    assert engine_attributes.fromOptions(["forceModel=work"]) == dict(forceModel="work")
    for bad, message in (("drainedGap", "NAME=VALUE"), ("=1", "NAME=VALUE"), ("every=five", "not a Python literal"),
                         ("forceModel=wrok", "forceModel"), ("pressureLaw=2", "pressureLaw")):
        with pytest.raises(ValueError, match=message):
            engine_attributes.fromOptions([bad])
    import argparse
    with pytest.raises(SystemExit):  # a script's parser reports it as its usage error
        engine_attributes.fromOptions(["every=five"], argparse.ArgumentParser())
