"""The lumped model: one pore pressure for a closed cell, with no Darcy flow inside it.

When the cell drains much faster than it is loaded (``auto`` picks it from the drainage number, or
``mode='lumped'``), the pressure field is flat and one value carries it: du = -M dV/V from the walls' polyhedron
(M = Ew, or Ew / n with the porosity law), the walls loaded by u x area, the balls by nothing (a uniform pressure
has no gradient)."""
import math


class LumpedCell(object):
    """The cell's one pressure and the volume it was last updated at; ``state`` (a dict, or None before the first
    update) is what the engine saves with the scene."""

    def __init__(self, state=None):
        self.state = state

    @property
    def pressure(self):
        """u [Pa], or None before the first update."""
        return None if self.state is None else self.state["u"]

    @property
    def vapour(self):
        """The vapour of a cavitated cell [Pa below the floor], 0 if none."""
        return 0.0 if self.state is None else self.state.get("vapour", 0.0)

    def set(self, u, vapour=0.0):
        if self.state is not None:
            self.state["u"], self.state["vapour"] = float(u), float(vapour)

    def wallForces(self, core, wallPos, interior, stiffness, initial=None, floor=float("-inf")):
        """Update u from the cell's volume change since the last call and return the pore forces on the walls
        [N] (rows of ``core``'s walls); the first call starts from *initial* (default 0) at the volume it finds.
        *stiffness*(volume) is the fluid's stiffness M [Pa] against the cell's volumetric strain at that volume
        [m3]: Ew for the paper's law, Ew / n for the porosity law (n the cell's porosity).
        Below *floor* [Pa] the fluid cavitates as the core's does (pkg/Cavitation.hpp): u stays at the floor and
        the rest is kept as vapour, filled first when the cell is compressed again. FloatingPointError if u is no
        longer finite."""
        areas, inward, volume = core.cellGeometry(wallPos, interior)
        if self.state is None:
            self.state = {"u": 0.0 if initial is None else initial, "volume": volume}
        state = self.state
        strain = (volume - state["volume"]) / state["volume"]
        liquid = state["u"] - state.get("vapour", 0.0) - stiffness(volume) * strain
        state["u"], state["vapour"] = (floor, floor - liquid) if liquid < floor else (liquid, 0.0)
        state["volume"] = volume
        if not math.isfinite(state["u"]):
            raise FloatingPointError("MeasurementSphereFlowEngine (lumped): non-finite pore pressure; check the walls")
        return -(state["u"] * areas)[:, None] * inward
