"""The halo a core holding part of a cell needs (pkg/Partition.hpp): how wide, and which balls it misses.

Pure functions on arrays, for msflow.mpi_fluid (yade.mpy's workers) and its tests."""
import numpy as np


def haloWidth(sphereRadii, radii):
    """rho_max + r_max [m]: how far from an own ball the halo must reach (pkg/Partition.hpp), from a core's
    measurement-sphere radii (FluidCore.sphereRadii) and its balls' radii."""
    if not len(radii):
        return 0.0
    return float(np.max(sphereRadii) + np.max(radii))


def missingNeighbours(ids, positions, own, present, width):
    """The ids among *ids* (centres *positions*) within *width* of a ball of *own* and not in *present*."""
    ids = np.asarray(ids, dtype=int)
    pos = np.asarray(positions, dtype=float).reshape(-1, 3)
    if not len(own) or width <= 0:
        return np.zeros(0, dtype=int)
    row = {int(i): k for k, i in enumerate(ids)}
    mine = pos[[row[int(i)] for i in own]]
    # cells of the width: a neighbour is in the 27 cells around a ball's own
    cell = np.floor((pos - pos.min(axis=0)) / width).astype(np.int64)
    span = cell.max(axis=0) + 3
    key = ((cell[:, 0] + 1) * span[1] + cell[:, 1] + 1) * span[2] + cell[:, 2] + 1
    order = np.argsort(key, kind="stable")
    sortedKey = key[order]
    mineCell = np.floor((mine - pos.min(axis=0)) / width).astype(np.int64)
    near = np.zeros(len(ids), dtype=bool)
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            for dz in (-1, 0, 1):
                k = ((mineCell[:, 0] + 1 + dx) * span[1] + mineCell[:, 1] + 1 + dy) * span[2] + mineCell[:, 2] + 1 + dz
                lo, hi = np.searchsorted(sortedKey, k, "left"), np.searchsorted(sortedKey, k, "right")
                counts = hi - lo
                if not counts.sum():
                    continue
                owner = np.repeat(np.arange(len(mine)), counts)
                start = np.repeat(lo - np.concatenate([[0], np.cumsum(counts)[:-1]]), counts)
                cand = order[np.arange(counts.sum()) + start]
                close = np.einsum("ij,ij->i", pos[cand] - mine[owner], pos[cand] - mine[owner]) < width * width
                near[cand[close]] = True
    have = np.zeros(len(ids), dtype=bool)
    have[[row[int(i)] for i in present if int(i) in row]] = True
    return ids[near & ~have]
