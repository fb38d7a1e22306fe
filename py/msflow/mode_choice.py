"""``auto``'s judgement: which fluid model the scene needs now (:func:`msflow.drainage.pickMode` decides).

At each update the loading rate is the walls' fastest speed over the cell's extent since the last update, and
with it the drainage number. Whether the walls close a cell (the lumped model needs one) is fixed by their
topology, so it is judged when the engine scans the scene, not at every update."""
import numpy as np

from .drainage import drainageNumber, pickMode


def closesCell(core, interior, wallPos):
    """Whether the core's walls at *wallPos* close a cell around the point *interior*."""
    if not len(wallPos):
        return False
    try:
        core.cellGeometry(wallPos, interior)
    except ValueError:
        return False
    return True


class ModeChoice(object):
    """What ``auto`` remembers between updates: the walls' last positions (the loading rate), the last drainage
    number, and the scene's topology and grain scale from the last scan."""

    def __init__(self):
        self.previousWalls = None
        self.drainage = float("nan")
        self.closed = False
        self.meanSphereRadius = 0.0

    def scanned(self, core, interior, wallPos):
        """After the engine (re)built its core: the topology (walls at *wallPos* around the point *interior*) and
        the grain scale, fixed until the next scan."""
        self.closed = closesCell(core, interior, wallPos)
        rho = core.sphereRadii()
        self.meanSphereRadius = float(np.mean(rho)) if len(rho) else 0.0

    def judge(self, settings, current, balls, wallPos, dt):
        """(mode, reason) for the update covering *dt* [s]; *settings* is the engine (its attributes)."""
        previous = self.previousWalls
        rate = 0.0
        points = balls if balls is not None and len(balls) > 1 else wallPos
        extent = float(np.ptp(points, axis=0).max()) if len(points) > 1 else 0.0
        if previous is not None and previous.shape == wallPos.shape and dt > 0 and extent > 0:
            rate = float(np.abs(wallPos - previous).max()) / dt / extent
        self.previousWalls = wallPos.copy()
        c = settings.permeability * settings.fluidModulus / (settings.fluidDensity * settings.gravity)
        self.drainage = drainageNumber(extent, c, rate)
        rho = self.meanSphereRadius
        grain = (rho / extent) ** 2 if rho > 0 and extent > 0 else None
        return pickMode(self.drainage, current, permeability=settings.permeability, drained=bool(settings.drainedWalls),
                        closed=self.closed and len(wallPos) > 0, lumpedBelow=settings.lumpedBelow,
                        undrainedAbove=settings.undrainedAbove, grainRatio=grain)
