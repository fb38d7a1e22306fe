"""A core holding part of a cell, from Python (FluidCore.setPartition, msflow.halo): two cores in threads with an
exchange written in Python give the owned balls the whole cell's update; the halo's width is the spheres' reach."""
import threading

import numpy as np
import pytest

from conftest import box_planes
from msflow import _core
from msflow.core import FluidCore
from msflow.halo import haloWidth, missingNeighbours


def packing(n=400, spread=0.3, seed=4):
    lo, hi = np.zeros(3), np.array([0.06, 0.04, 0.04])
    pos, radii, _ = _core.relaxedPacking(n, lo, hi, 0.0025, spread, seed, 300)
    return pos, radii, lo, hi


def core_on(pos, radii, lo, hi):
    core = FluidCore(wallImages=True)
    core.setBalls(pos, radii)
    core.setWalls(planes=box_planes(lo, hi))
    return core


@pytest.mark.parametrize("rule", ["packing", "ball"])
@pytest.mark.parametrize("spread", [0.0, 0.3])
def test_the_halo_width_holds_every_link_of_the_spheres(rule, spread):
    """A sphere's links (its members and Darcy neighbours) all lie within the width, and the width is not far
    beyond the longest of them."""
    pos, radii, lo, hi = packing(400, spread)
    core = FluidCore(sphereRadius=rule)
    core.setBalls(pos, radii)
    core.setWalls(planes=box_planes(lo, hi))
    core.step(pos, 1e-5)
    _, _, distance, link = core.links()[:4]
    longest = distance[link.astype(bool)].max()
    width = haloWidth(core.sphereRadii(), radii)
    assert longest < width < 1.25 * longest


def test_missing_neighbours_are_those_within_the_width_that_are_absent():
    rng = np.random.default_rng(3)
    pos = rng.random((800, 3))
    ids = np.arange(800) * 3 + 5
    own = ids[pos[:, 0] < 0.4]
    width = 0.1
    ownPos = pos[pos[:, 0] < 0.4]
    near = {int(i) for i, x in zip(ids, pos) if np.min(np.linalg.norm(ownPos - x, axis=1)) < width}
    present = sorted(i for i in near if i % 2)
    assert set(missingNeighbours(ids, pos, own, present, width).tolist()) == {i for i in near if not i % 2}
    assert len(missingNeighbours(ids, pos, own, sorted(near), width)) == 0


class Board(object):
    """Where two threads' cores meet: a barrier, one value per ball of the cell, a slot per core."""

    def __init__(self, cores, balls):
        self.barrier = threading.Barrier(cores, timeout=60)
        self.cell = np.zeros(balls)
        self.slots = [None] * cores


class ThreadExchange(object):
    def __init__(self, board, rank, cellIndex, owned):
        self.board, self.rank, self.cellIndex, self.owned = board, rank, np.asarray(cellIndex), np.asarray(owned, bool)

    def refresh(self, values):
        values = np.array(values)
        self.board.cell[self.cellIndex[self.owned]] = values[self.owned]
        self.board.barrier.wait()
        values[~self.owned] = self.board.cell[self.cellIndex[~self.owned]]
        self.board.barrier.wait()
        return values

    def _reduce(self, values, op):
        self.board.slots[self.rank] = np.array(values)
        self.board.barrier.wait()
        out = op(np.array(self.board.slots), axis=0)
        self.board.barrier.wait()
        return out

    def sum(self, values):
        return self._reduce(values, np.sum)

    def max(self, values):
        return self._reduce(values, np.max)


def test_two_cores_in_threads_give_the_owned_balls_the_whole_cells_update():
    pos, radii, lo, hi = packing()
    whole = core_on(pos, radii, lo, hi)
    rng = np.random.default_rng(8)
    steps = [pos + rng.normal(0, 2e-6, pos.shape) * (k + 1) for k in range(4)]
    expected = []
    for x in steps:
        whole.step(x, 2e-4)
        expected.append((whole.pressures(), whole.ballForces(), whole.wallForces()))
    width = 1.02 * haloWidth(whole.sphereRadii(), radii)
    cut = 0.5 * (lo[0] + hi[0])
    parts = []
    for rank, mine in enumerate((pos[:, 0] < cut, pos[:, 0] >= cut)):
        near = np.array([np.min(np.linalg.norm(pos[mine] - x, axis=1)) < width for x in pos])
        cellIndex = np.flatnonzero(mine | near)
        parts.append((cellIndex, mine[cellIndex]))
    board = Board(2, len(pos))
    results, errors = [[], []], []

    def run(rank):
        cellIndex, owned = parts[rank]
        try:
            core = core_on(pos[cellIndex], radii[cellIndex], lo, hi)
            core.setPartition(owned, ThreadExchange(board, rank, cellIndex, owned))
            core.setDisorderRatio(whole.disorderRatio())
            for x in steps:
                core.step(x[cellIndex], 2e-4)
                results[rank].append((core.pressures(), core.ballForces(), core.wallForces()))
        except Exception as err:  # (reported by the test, not lost in the thread)
            errors.append(err)
            board.barrier.abort()

    threads = [threading.Thread(target=run, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    assert whole.diagnostics()["substeps"] > 1
    for k, (p, f, w) in enumerate(expected):
        for rank, (cellIndex, owned) in enumerate(parts):
            pk, fk, wk = results[rank][k]
            assert np.abs(pk[owned] - p[cellIndex[owned]]).max() <= 1e-10 * np.abs(p).max()
            assert np.abs(fk[owned] - f[cellIndex[owned]]).max() <= 1e-10 * np.abs(f).max()
            assert np.abs(wk - w).max() <= 1e-10 * np.abs(w).max()


def test_an_error_in_the_exchange_comes_out_of_the_update():
    pos, radii, lo, hi = packing(150)
    core = core_on(pos, radii, lo, hi)

    class Broken(object):
        def refresh(self, values):
            raise ConnectionError("the other core went away")

        def sum(self, values):
            return values

        def max(self, values):
            return values

    core.setPartition(np.ones(len(pos)), Broken())
    core.setDisorderRatio(0.9)
    with pytest.raises(ConnectionError, match="went away"):
        core.step(pos, 1e-4)
    with pytest.raises(ValueError, match="one flag per ball"):
        core.setPartition(np.ones(3), Broken())
    with pytest.raises(ValueError, match="refresh, sum and max"):
        core.setPartition(np.ones(len(pos)), object())
