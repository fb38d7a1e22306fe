"""Python face of the msflow C++ core: keyword parameters, numpy arrays, errors that name the argument."""
import os

import numpy as np

from . import _core
from .paper import PAPER_FLUID_MODULUS, PAPER_PERMEABILITY

# name: (default, unit, documentation). One table gives the constructor, the checks and the docstring.
CORE_PARAMETERS = {
    "fluidModulus": (PAPER_FLUID_MODULUS, "Pa",
        "Modulus Ew of the pore fluid: a measurement sphere's pore pressure changes by -Ew x its volumetric strain "
        "(compression raises it). The reference paper's Table 1 value (its text says 2.3x10^6.5 Pa, for air in the "
        "water)."),
    "permeability": (PAPER_PERMEABILITY, "m/s",
        "Bulk (hydraulic) permeability k of Darcy's law between measurement spheres; 0: no flow."),
    "fluidDensity": (1000.0, "kg/m3",
        "Fluid density rho_w, converting k into k/(rho_w g)."),
    "gravity": (9.81, "m/s2",
        "g in k/(rho_w g) (the fluid carries no weight: pressures are excess)."),
    "sphereFactor": (2.0, "-",
        "f: a ball's measurement sphere reaches (f - 1) radii beyond the ball (the paper: radius 2R)."),
    "sphereRadius": ("packing", "-",
        "How sphereFactor sizes each sphere: 'packing', r + (f - 1) r_mean (the shell around the ball measured in the "
        "packing's mean radius, so that a fine ball's sphere holds as many neighbours as any), or 'ball', f r (the "
        "paper's rule as written, which leaves a fine ball of a graded packing a sphere of 2-5 members: doc/method.md)."
        " Equal radii: the same spheres."),
    "skin": (0.1, "mean radii",
        "smallest neighbour-list skin: a ball's candidates are kept until it moved half the skin, then it alone is "
        "searched again; the skin widens (up to 1 mean radius) where full rebuilds come often, and never changes the "
        "results (doc/method.md, section 1)"),
    "darcy": (True, "-",
        "exchange fluid between spheres by Darcy's law (False: every sphere undrained)"),
    "substepping": (True, "-",
        "Split each explicit Darcy step below its stability bound."),
    "darcyScheme": ("explicit", "-",
        "How Darcy exchange advances an update: 'explicit', in sub-steps below the stability bound (their number grows "
        "as Ew k: at water's modulus most of a drained update's cost), or 'implicit', one backward-Euler step over the "
        "whole update solved by conjugate gradients (stable at any step; a mode of decay rate lambda falls by 1 / (1 + "
        "lambda dt) instead of exp(-lambda dt), so the slow modes are right to first order in dt and the stiffest "
        "vanish, and under a steady load it holds the steady state at any interval, where the sub-steps keep only "
        "part of each mode faster than the interval; it pays at water's modulus with several DEM steps per update: "
        "doc/method.md, 'Stability and sub-stepping', doc/notes/darcy-schemes.md)."),
    "networkCorrection": (True, "-",
        "Give the sphere network the input permeability (see doc/method.md)."),
    "wallImages": (False, "-",
        "plane walls enter the strain and pressure-gradient fits of the spheres they cut as the mirror images of the "
        "sphere's members (pressure reflected evenly at a closed wall, oddly about a drained wall's) instead of as one "
        "foot point: the seepage force by a wall then stays bounded without damping (doc/method.md section 10)"),
    "drainedGap": (False, "-",
        "with wallImages, a member's image across a drained wall enters the pressure-gradient fit of the sphere but "
        "not its strain: a ball nearing a drained wall compresses the gap that the drain empties, not its sphere. "
        "It removes the real negative modes of the coupled system in a drained wall's layer of balls, which stopped "
        "Mandel's column at damping 0.2; False: the images enter the strain as at a closed wall, where the figures of "
        "doc/ were measured (doc/method.md section 10, 8.)"),
    "cellVolumeConstraint": (True, "-",
        "with the consistent force model and walls that close a cell, shift every pressure by one amount at each update"
        " so that the mean pressure follows the cell's volume change (-Ew dV/V by volume weight; porosity law: -(Ew/n) "
        "dV/V by pore volume): the spheres' overlapping, one-sided strains at the walls do not sum to it. It changes no"
        " ball force, only the walls' (doc/method.md section 7)"),
    "minimumPressure": (float("-inf"), "Pa",
        "the lowest excess pore pressure the fluid takes: cavitation pressure - back pressure (about -100 kPa for "
        "water with no back pressure applied). A sphere pulled below it stays at it and keeps the rest as vapour, "
        "which compression or inflow fills before its pressure rises again (vapour()); the cell-volume constraint and "
        "the floor then come before the pore forces. -inf: no cavitation (doc/method.md section 11)"),
    "forceModel": ("consistent", "-",
        "'consistent': u x wetted area on walls, seepage force -(V/phi) grad u on balls (V the ball's volume, phi its "
        "sphere's solid fraction; Terzaghi's principle holds; below damping 0.5 an undamped run at walls can gain "
        "energy unless wallImages is set, doc/method.md section 10); 'work': the same walls, and on balls the virtual "
        "work of the pressures' deviation from their mean on the strain measure, a conservative coupling that pushes "
        "the balls by a wall onto it or off it (a consolidation drains far too fast: a finding, not a model to use); "
        "'paper': the paper's area formulas as written (see doc/method.md)."),
    "pressureLaw": ("paper", "-",
        "'paper': du = -Ew deps_v; 'porosity': du = -(Ew/n) deps_v with n the sphere's porosity."),
}

#: The parameters that name a choice (their defaults are strings).
CHOICES = tuple(name for name, (default, *_) in CORE_PARAMETERS.items() if isinstance(default, str))

#: The parameters that are True or False (their defaults say which).
FLAGS = tuple(name for name, (default, *_) in CORE_PARAMETERS.items() if isinstance(default, bool))


def _autoThreads(spheres):
    """Threads worth giving the core beside a single-threaded DEM that waits for it: two from 1,000 spheres
    when the machine has two cores (below that, waking the second thread costs about what it saves)."""
    return 2 if spheres >= 1000 and (os.cpu_count() or 1) >= 2 else 1


def _doc_table():
    rows = []
    for name, (default, unit, doc) in CORE_PARAMETERS.items():
        rows.append(f"    {name} (default {default!r}, {unit}): {doc}")
    return "\n".join(rows)


def as_points(value, name, count=None):
    """Return ``value`` as a C-contiguous float64 array of shape (n, 3); ValueError naming ``name`` if not."""
    try:
        a = np.ascontiguousarray(value, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{name}: cannot be read as an (n, 3) float array ({err})") from None
    if a.size == 0:
        a = a.reshape(0, 3)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"{name}: expected shape (n, 3), got {a.shape}")
    if count is not None and a.shape[0] != count:
        raise ValueError(f"{name}: expected {count} rows, got {a.shape[0]}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: contains non-finite values (row {int(np.argwhere(~np.isfinite(a))[0][0])})")
    return a


def as_scalars(value, name, count=None):
    """Return ``value`` as a C-contiguous float64 array of shape (n,); ValueError naming ``name`` if not."""
    try:
        a = np.ascontiguousarray(value, dtype=np.float64).reshape(-1) if np.ndim(value) <= 1 else None
    except (TypeError, ValueError) as err:
        raise ValueError(f"{name}: cannot be read as a 1-d float array ({err})") from None
    if a is None:
        raise ValueError(f"{name}: expected a 1-d array, got shape {np.shape(value)}")
    if count is not None and a.shape[0] != count:
        raise ValueError(f"{name}: expected {count} entries, got {a.shape[0]}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: contains non-finite values (entry {int(np.argwhere(~np.isfinite(a))[0][0])})")
    return a


#: The core's update in stages, as :meth:`FluidCore.diagnostics` names their wall times (``time<Stage>`` for the
#: last update, ``totalTime<Stage>`` summed): membership (displacements, candidate lists, members), the strain
#: fit, the pressure law, Darcy exchange (with cavitation), the pore forces (with the cell-volume constraint).
CORE_STAGES = ("Membership", "StrainFit", "Pressure", "Darcy", "Forces")


class FluidCore(_core.CoreImpl):
    __doc__ = f"""Measurement-sphere pore-fluid core on numpy arrays (no YADE needed).

    Walls are rigid bodies that translate: planes (a point and a normal pointing into the fluid) and
    triangular facets, numbered planes first. Pressures are excess pore pressures [Pa], compression positive.

    Parameters (keyword arguments, also readable and settable as attributes):
{_doc_table()}

    Typical use::

        core = FluidCore(fluidModulus=6.3e6, permeability=1e-3)
        core.setBalls(positions, radii)
        core.setWalls(planes=(points, normals))
        core.step(newPositions, dt)          # one fluid update covering dt seconds
        core.pressures(), core.ballForces(), core.wallForces(), core.diagnostics()
    """

    def __init__(self, **kwargs):
        super().__init__()
        unknown = set(kwargs) - set(CORE_PARAMETERS)
        if unknown:
            raise ValueError(f"{sorted(unknown)[0]}: unknown parameter (known: {', '.join(CORE_PARAMETERS)})")
        values = {name: spec[0] for name, spec in CORE_PARAMETERS.items()}
        values.update(kwargs)
        object.__setattr__(self, "_values", values)
        self._apply(values)
        object.__setattr__(self, "_wallCount", 0)
        object.__setattr__(self, "_threads", None)

    @property
    def threads(self):
        """OpenMP threads of :meth:`step`: None (default) runs it on the process's setting (OMP_NUM_THREADS,
        ``_core.setThreads``); n >= 1 on n threads, 0 on two from 1,000 spheres up when the machine has two
        cores, else one; the caller's setting is restored afterwards. Results are the same for any count."""
        return self._threads

    @threads.setter
    def threads(self, n):
        if n is not None and (isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0):
            raise ValueError(f"threads: expected an integer >= 0 or None, got {n!r}")
        object.__setattr__(self, "_threads", None if n is None else int(n))

    def _apply(self, values):
        for name in FLAGS:
            if not isinstance(values[name], (bool, np.bool_)):
                raise ValueError(f"{name}: expected True or False, got {values[name]!r}")
        for name in CHOICES:
            if not isinstance(values[name], str):
                raise ValueError(f"{name}: expected a string, got {values[name]!r}")
        numbers = {}
        for name in ("fluidModulus", "permeability", "fluidDensity", "gravity", "sphereFactor", "skin", "minimumPressure"):
            try:
                numbers[name] = float(values[name])
            except (TypeError, ValueError):
                raise ValueError(f"{name}: expected a number, got {values[name]!r}") from None
        flags = {name: bool(values[name]) for name in FLAGS}
        choices = {name: values[name] for name in CHOICES}
        self.setParameters(dict(numbers, **flags, **choices))

    def __getattr__(self, name):
        values = self.__dict__.get("_values", {})
        if name in values:
            return values[name]
        raise AttributeError(name)

    def __setattr__(self, name, value):
        if name in CORE_PARAMETERS:
            values = dict(self._values)
            values[name] = value
            self._apply(values)
            self._values[name] = value
        else:
            object.__setattr__(self, name, value)

    def setBalls(self, positions, radii):
        """Set the balls: centres (n, 3) [m] and radii (n,) [m]. Pressures restart at zero."""
        pos = as_points(positions, "positions")
        r = as_scalars(radii, "radii", pos.shape[0])
        bad = np.flatnonzero(r <= 0)
        if bad.size:
            raise ValueError(f"radii: entry {bad[0]} must be > 0, got {r[bad[0]]}")
        super().setBalls(pos, r)

    def setWalls(self, planes=None, facets=None, facetPositions=None, areas=None, drained=None, drainedPressures=None):
        """Set the walls.

        planes: (points (p, 3), normals (p, 3)), each normal pointing into the fluid; the point is the
        wall's body position passed later to :meth:`step`.
        facets: vertices (f, 3, 3) [m]; facetPositions (f, 3) their body positions (default: centroids).
        areas: wetted area per wall [m2], 0 to compute it (clipping each wall by the others); drained:
        per wall, True holds its pore pressure at drainedPressures [Pa] (default 0).
        """
        if planes is None:
            points, normals = np.zeros((0, 3)), np.zeros((0, 3))
        else:
            try:
                points, normals = planes
            except (TypeError, ValueError):
                raise ValueError("planes: expected a pair (points, normals)") from None
        points = as_points(points, "planes (points)")
        normals = as_points(normals, "planes (normals)", points.shape[0])
        zero = np.flatnonzero(np.linalg.norm(normals, axis=1) == 0) if len(normals) else []
        if len(zero):
            raise ValueError(f"planes (normals): normal {zero[0]} is zero")
        if facets is None:
            verts = np.zeros((0, 9))
        else:
            v = np.asarray(facets, dtype=np.float64)
            if v.size == 0:
                v = v.reshape(0, 3, 3)
            if v.ndim != 3 or v.shape[1:] != (3, 3):
                raise ValueError(f"facets: expected shape (f, 3, 3), got {v.shape}")
            if not np.all(np.isfinite(v)):
                raise ValueError("facets: contains non-finite values")
            verts = np.ascontiguousarray(v.reshape(-1, 9))
        nf = verts.shape[0]
        if facetPositions is None:
            fpos = np.ascontiguousarray(verts.reshape(-1, 3, 3).mean(axis=1)) if nf else np.zeros((0, 3))
        else:
            fpos = as_points(facetPositions, "facetPositions", nf)
        nw = points.shape[0] + nf
        areas = np.zeros(nw) if areas is None else as_scalars(areas, "areas", nw)
        if np.any(areas < 0):
            raise ValueError("areas: must be >= 0 (0: computed)")
        drainedArr = np.zeros(nw) if drained is None else as_scalars(np.asarray(drained, dtype=float), "drained", nw)
        held = np.zeros(nw) if drainedPressures is None else as_scalars(drainedPressures, "drainedPressures", nw)
        super().setWalls(points, normals, verts, fpos, areas, drainedArr, held)
        object.__setattr__(self, "_wallCount", nw)

    def setPartition(self, owned, exchange):
        """Make this core the holder of part of a cell (pkg/Partition.hpp): *owned* (n,) marks the balls it answers
        for, the others being its halo, which must hold every ball within rho_max + r_max of an owned one;
        *exchange* reaches the cores holding the other parts, each of which calls this, and then every update, at
        the same time: ``refresh(values)`` returns values (n,) with every halo row its owner's, ``sum(values)`` and
        ``max(values)`` the element-wise total and maximum over the cores (msflow.mpi_fluid does it over yade.mpy's
        workers). The owned balls' pressures, strains and forces and the walls' forces are then the whole cell's;
        the halo rows are not. Set the whole cell's disorder ratio (setDisorderRatio) with networkCorrection.
        A new setBalls makes the core whole again."""
        mask = np.ascontiguousarray(np.asarray(owned, dtype=bool).astype(np.float64))
        if mask.shape != (self.ballCount(),):
            raise ValueError(f"owned: expected one flag per ball ({self.ballCount()}), got shape {mask.shape}")
        missing = [m for m in ("refresh", "sum", "max") if not callable(getattr(exchange, m, None))]
        if missing:
            raise ValueError(f"exchange: needs methods refresh, sum and max (missing: {', '.join(missing)})")
        super().setPartition(mask, exchange)

    def _stepInput(self, positions, dt, wallPositions):
        pos = as_points(positions, "positions", self.ballCount())
        wp = self.referenceWallPositions() if wallPositions is None else as_points(wallPositions, "wallPositions", self.wallCount())
        try:
            dt = float(dt)
        except (TypeError, ValueError):
            raise ValueError(f"dt: expected a number, got {dt!r}") from None
        return pos, wp, dt

    def step(self, positions, dt, wallPositions=None):
        """One fluid update covering ``dt`` [s], from the last configuration to ``positions`` (n, 3) and
        ``wallPositions`` (w, 3) (default: walls where they were)."""
        pos, wp, dt = self._stepInput(positions, dt, wallPositions)
        if self._threads is None:
            super().step(pos, wp, dt)
        else:
            super().stepOnThreads(pos, wp, dt, self.stepThreads())

    def startStep(self, positions, dt, wallPositions=None):
        """:meth:`step` on a worker thread of the core, on :attr:`threads` threads (None: one): returns at
        once, so the caller can go on with its own work. The next call of any method waits for the update
        (:meth:`finishStep` only waits) and raises what it raised. The results are those of :meth:`step`."""
        pos, wp, dt = self._stepInput(positions, dt, wallPositions)
        super().startStep(pos, wp, dt, 1 if self._threads is None else self.stepThreads())

    def stepThreads(self):
        """The OpenMP threads :meth:`step` runs on (see :attr:`threads`)."""
        if self._threads is None:
            return _core.threads()
        return self._threads or _autoThreads(self.ballCount())

    def fluidStiffnessProduct(self, displacements):
        """K_f v [N] for a displacement field v (n, 3) [m] of the balls, walls held: minus the pore forces that
        the undrained pressure term alone adds when the balls move by v from the last update's configuration,
        linearised (the core's own strain fit, pressure law and force model). Changes no state; needs one
        :meth:`step` first. Its largest eigenvalue over the masses bounds the DEM step
        (:func:`msflow.fluid_stiffness.largestEigenvalue`)."""
        return super().fluidStiffnessProduct(as_points(displacements, "displacements", self.ballCount()))

    def wallFluidStiffness(self):
        """The walls' fluid stiffness (walls x walls) [N/m], in the core's wall order: entry (w, j) is the outward
        pore force on wall w per metre that wall j moves into the cell from the last update's configuration, the
        balls held (the undrained term, the force model and the cell-volume constraint, linearised). Within a step
        that is what a wall servo faces: several times the cell's M A_w A_j / V at a closed wall, whose cutting
        spheres alone are strained, and 0 on a drained wall's row, whose pressure is held. Changes no state;
        needs one :meth:`step` first."""
        return super().wallFluidStiffness()

    def setPressures(self, pressures):
        """Impose the pore pressure of every sphere [Pa] (its vapour, if cavitated, is kept: see setVapour)."""
        super().setPressures(as_scalars(pressures, "pressures", self.ballCount()))

    def setVapour(self, vapour):
        """Impose every sphere's vapour [Pa below minimumPressure, >= 0]: the state that vapour() reads."""
        super().setVapour(as_scalars(vapour, "vapour", self.ballCount()))

    def exchange(self, dt):
        """Darcy exchange alone over ``dt`` [s] on the network of the last update."""
        try:
            dt = float(dt)
        except (TypeError, ValueError):
            raise ValueError(f"dt: expected a number, got {dt!r}") from None
        super().exchange(dt)
