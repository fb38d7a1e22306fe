"""Scenes for the core's Python tests: random packings in boxes closed by six planes."""
import numpy as np
import pytest


def box_planes(lo, hi):
    """Six planes bounding [lo, hi] (order -x +x -y +y -z +z), normals into the box."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    points = np.array([lo, hi, lo, hi, lo, hi])
    normals = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    return points, normals


@pytest.fixture
def lattice_box():
    """A jittered cubic lattice of 6x6x6 balls of radius 5 mm in its box (seeded)."""
    rng = np.random.default_rng(2024)
    r = 0.005
    idx = np.stack(np.meshgrid(*[np.arange(6)] * 3, indexing="ij"), -1).reshape(-1, 3)
    pos = r + 2 * r * idx + rng.uniform(-0.1 * r, 0.1 * r, idx.shape)
    return pos, np.full(len(pos), r), np.zeros(3), np.full(3, 12 * r)
