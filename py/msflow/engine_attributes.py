"""The attributes of :class:`msflow.MeasurementSphereFlowEngine`, declared once (as YADE declares an engine's
attributes in one table): name, default, unit, documentation and check. The constructor, the ValueErrors
and the docstring are all made from this table; the attributes the core shares take their default, unit and
documentation from the core's table, so each is written once in Python."""
import ast
import difflib
import math

from .core import CORE_PARAMETERS

MODES = ("auto", "coupled", "undrained", "lumped")

#: The attributes the engine hands to its core as they are (darcy and wallImages it chooses itself: darcy off in
#: mode 'undrained', wallImages by NewtonIntegrator's damping when None).
CORE_SHARED = ("fluidModulus", "permeability", "fluidDensity", "gravity", "sphereFactor", "sphereRadius", "substepping",
               "darcyScheme", "networkCorrection", "drainedGap", "cellVolumeConstraint", "forceModel", "pressureLaw")


def _number(low=None, low_open=False, allow_zero=True):
    def check(name, value):
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{name}: expected a number, got {value!r}") from None
        if not math.isfinite(v):
            raise ValueError(f"{name}: must be finite, got {value!r}")
        if low is not None and (v < low or (low_open and v == low) or (not allow_zero and v == 0)):
            raise ValueError(f"{name}: must be {'>' if low_open else '>='} {low}, got {value!r}")
        return v
    return check


def _numberOrNone(name, value):
    return None if value is None else _number()(name, value)


def _nonNegativeOrNone(name, value):
    return None if value is None else _number(0)(name, value)


def minimumPressure(cavitationPressure, backPressure):
    """The lowest excess pore pressure [Pa] the core lets the fluid take: cavitationPressure - backPressure, both
    absolute; -inf without cavitation. ValueError naming the attribute for a pair that makes no sense."""
    if cavitationPressure is None:
        return float("-inf")
    if backPressure is None:
        raise ValueError("cavitationPressure: needs backPressure, the absolute pore pressure at zero excess pressure "
                         "(one atmosphere, 101.3e3 Pa, with no back pressure applied)")
    for name, value in (("cavitationPressure", cavitationPressure), ("backPressure", backPressure)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
            raise ValueError(f"{name}: must be an absolute pressure, a finite number >= 0 [Pa], got {value!r}")
    if cavitationPressure > backPressure:
        raise ValueError(f"cavitationPressure: must not exceed backPressure ({backPressure!r} Pa), got "
                         f"{cavitationPressure!r}: the water would cavitate at rest")
    return float(cavitationPressure) - float(backPressure)


def _choice(options):
    def check(name, value):
        if value not in options:
            raise ValueError(f"{name}: expected one of {', '.join(map(repr, options))}, got {value!r}")
        return value
    return check


def _flag(name, value):
    if not isinstance(value, bool):
        raise ValueError(f"{name}: expected True or False, got {value!r}")
    return value


def _flagOrAuto(name, value):
    if value is not None and not isinstance(value, bool):
        raise ValueError(f"{name}: expected None (the engine chooses), True or False, got {value!r}")
    return value


def _every(name, value):
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ValueError(f"{name}: expected an integer >= 0 (0: automatic), got {value!r}")
    return value


_threads = _every  # the same check: an integer >= 0, 0 automatic


def _ids(name, value):
    if value is None:
        return None
    try:
        ids = [int(i) for i in value]
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a list of body ids or None, got {value!r}") from None
    if any(i < 0 for i in ids):
        raise ValueError(f"{name}: body ids must be >= 0")
    return ids


def _shared(name, check):
    """An attribute the engine hands its core as it is: default, unit and documentation from the core's table
    (msflow.core.CORE_PARAMETERS, held to the C++ defaults by tests/py/test_parameter_tables.py), the check here."""
    default, unit, doc = CORE_PARAMETERS[name]
    return default, unit, check, doc


# name: (default, unit, check, documentation)
ATTRIBUTES = {
    "fluidModulus": _shared("fluidModulus", _number(0, low_open=True)),
    "permeability": _shared("permeability", _number(0)),
    "fluidDensity": _shared("fluidDensity", _number(0, low_open=True)),
    "gravity": _shared("gravity", _number(0, low_open=True)),
    "sphereFactor": _shared("sphereFactor", _number(1)),
    "sphereRadius": _shared("sphereRadius", _choice(("packing", "ball"))),
    "mode": ("auto", "-", _choice(MODES),
             "What to model: 'coupled' (per-sphere pressures and Darcy flow, the paper's method), 'undrained' "
             "(per-sphere pressures, no flow), 'lumped' (one pressure for a closed cell whose drainage time is far "
             "below the loading time), or 'auto', which picks one from the drainageNumber and prints why."),
    "every": (0, "DEM steps", _every,
              "DEM steps between fluid updates; 0 chooses it (msflow.fluid_stiffness): the pore fluid acts on a ball as "
              "a spring of stiffness ~M (pi r^2)^2 / V_sphere, which the update holds between updates, a delay that "
              "feeds oscillations; the interval is the largest that NewtonIntegrator's damping outweighs by 4x (1 "
              "without damping) and that keeps the held spring stable, at most 50. Re-chosen when O.dt or the "
              "damping changes."),
    "forceModel": _shared("forceModel", _choice(("consistent", "work", "paper"))),
    "pressureLaw": _shared("pressureLaw", _choice(("paper", "porosity"))),
    "substepping": _shared("substepping", _flag),
    "darcyScheme": _shared("darcyScheme", _choice(("explicit", "implicit"))),
    "networkCorrection": _shared("networkCorrection", _flag),
    "wallImages": (None, "-", _flagOrAuto,
                   "Let plane walls enter the strain and pressure-gradient fits of the spheres they cut as the mirror "
                   "images of the sphere's members, each moving as its ball's image does, with the pressure reflected "
                   "evenly at a closed wall and oddly about a drained wall's (as the Darcy network's images are), "
                   "instead of as one foot point, so that the fits at a wall are two-sided. None (default): on for graded "
                   "balls (any two radii differ), where the one-sided fits drove balls of a sealed box millimetres "
                   "through their cages at any damping, and while NewtonIntegrator's damping is below 0.5, where they "
                   "made an undamped consolidation diverge; off for equal balls above it, where the equal-ball figures "
                   "of doc/ were measured (chosen again when the damping changes; doc/method.md sections 2, 9 and 10)."
                   " Plane walls only; facets keep their foot points."),
    "drainedGap": _shared("drainedGap", _flag),
    "relativeDrag": (False, "-", _flag,
                     "Darcy's drag on each ball's motion relative to the grains around it (msflow.relative_drag): "
                     "beta = n^2 rho_w g V / (k phi) per ball, held over each update interval as the part of the "
                     "relative motion it takes out in it, at most 1 / reach (so that neighbours moving against each "
                     "other do not overshoot). A rattler or a ball of a drained wall's layer then moves with the fluid "
                     "in its cage instead of being pushed through it; best with updates every step. Off (default), as in "
                     "the paper. Per-ball modes only; not with mpiFluid 'workers' or 'check'."),
    "dragPermeability": (None, "m/s", _nonNegativeOrNone,
                         "The grain-scale hydraulic conductivity k of relativeDrag; None (default): permeability. An "
                         "undrained specimen is sealed at its boundary, not in its pores: with permeability 0 give the "
                         "sand's own k here (0 itself is the sealed limit)."),
    "cellVolumeConstraint": _shared("cellVolumeConstraint", _flag),
    "cavitationPressure": (None, "Pa", _numberOrNone,
                           "Absolute pressure at which the pore water cavitates (about 2.3 kPa, water's vapour pressure at "
                           "20 C; 0 is as good at the scale of soil stresses). A sphere whose fluid is pulled below it "
                           "holds it and keeps the rest as vapour, which compression or inflow fills before its pressure "
                           "rises again, so the suction a dilating specimen builds is capped as in laboratory tests. "
                           "Needs backPressure. None (default): the fluid takes any suction, as in the paper "
                           "(doc/method.md section 11)."),
    "backPressure": (None, "Pa", _numberOrNone,
                     "Absolute pore pressure at zero excess pressure: the back pressure of a laboratory test, or one "
                     "atmosphere (101.3e3) with none applied. The engine's pressures stay excess pressures; the fluid "
                     "cavitates at cavitationPressure - backPressure. Used only with cavitationPressure."),
    "drainedWalls": ([], "body ids", _ids, "Walls at which the pore pressure is held at drainedPressure."),
    "drainedPressure": (0.0, "Pa", _number(), "Pore pressure held at the drained walls."),
    "ballIds": (None, "body ids", _ids, "Balls the fluid acts on; None: every Sphere in the scene."),
    "wallIds": (None, "body ids", _ids, "Walls the fluid acts on; None: every Box and Facet in the scene."),
    "lumpedBelow": (1.0, "-", _number(0, low_open=True), "auto picks 'lumped' when the drainageNumber is below this."),
    "undrainedAbove": (100.0, "-", _number(0, low_open=True), "auto picks 'undrained' when the drainageNumber is above this and the grain scale's (the same with the "
                   "measurement sphere's radius for the cell's extent) is above 1; else flow between neighbouring spheres "
                   "matters and it picks 'coupled'."),
    "servoLimit": (0.15, "-", _number(0),
                   "Largest ratio of the closed fluid's stiffness on a wall that a TriaxialStressController servoes "
                   "(M A x the servoed walls' area / V) to the wall's contact stiffness, checked at the first update and "
                   "whenever the fluid's stiffness or O.dt changes, drained cells too (over times shorter than their "
                   "drainage time they are springs): that controller ignores the fluid, and it lost the wall stress "
                   "from 0.23 on (doc/comparison.md); above the limit the run stops with a RuntimeError. 0: no check."),
    "threads": (0, "-", _threads,
                "OpenMP threads of the fluid core during an update. 0 chooses: with overlap, 1 (YADE keeps its own "
                "core busy meanwhile); without, 2 when updates come at most 5 DEM steps apart, for 1,000 balls or "
                "more, on a machine with 2 cores or more, else 1 (fewer balls, or rarer updates, gain nothing: see "
                "doc/performance.md). Results do not depend on it; use 1 when other runs keep every core busy (an "
                "idle OpenMP thread spins a while before it sleeps)."),
    "overlap": (True, "-", _flag,
                "Run the core's update (coupled and undrained) on a thread of its own while YADE computes the "
                "contacts of the same DEM step, when the machine has a core YADE's threads (-j) leave free. The "
                "positions are read at the start of the step, where they are the same as at this engine (YADE's "
                "engines move bodies through velocities, which NewtonIntegrator integrates), so the results are the "
                "same bit for bit. For this a PyRunner is put first in O.engines. An engine that sets positions "
                "itself before this one would make the update read the old ones: the engine checks the walls, warns "
                "and stops overlapping; for balls set it False."),
    "mpiFluid": ("master", "-", _choice(("master", "workers", "check")),
                 "Under yade.mpy, who updates the fluid: 'master', every ball on the master (the serial update, to the "
                 "bit; the workers send their positions and receive their forces: msflow.mpi_link); 'workers', each "
                 "worker its own balls' spheres, on a halo of its neighbours' that the engine widens to the spheres' "
                 "reach, after one update by the master, which makes one again whenever O.dt or the damping changes "
                 "(msflow.mpi_update); 'check', as 'workers', with the master's own update beside it from the same positions, its "
                 "largest differences in mpiCheck. Ignored in one process."),
    "verbose": (True, "-", _flag, "Print what auto picked and why, and rescans of the scene."),
}

# Results the engine updates (read-only): name -> documentation.
RESULTS = {
    "chosenMode": "Mode in use: the one asked for, or what auto picked.",
    "chosenEvery": "DEM steps between fluid updates in use.",
    "drainageNumber": "Drainage time L^2/c over loading time (the time for 1% strain at the walls' current rate); "
                      "c = k Ew / (rho_w g), L the cell's largest extent.",
    "updates": "Fluid updates done.",
    "lastError": "The exception that stopped the last run (YADE reports it as 'PyRunner error.'), or None.",
    "mpiCheck": "With mpiFluid='check': the largest relative differences of the workers' update from the master's "
                "(pressures, strains, ballForces, wallForces; each over its largest value) since the split.",
}


def docstring(summary):
    lines = [summary, "", "Attributes (keyword arguments of the constructor; readable and settable):", ""]
    for name, (default, unit, _, doc) in ATTRIBUTES.items():
        lines.append(f"  {name} (default {default!r}, {unit}): {doc}")
    lines += ["", "Results (read-only):", ""]
    lines += [f"  {name}: {doc}" for name, doc in RESULTS.items()]
    return "\n".join(lines)


def fromOptions(pairs, parser=None):
    """The engine attributes of a script's ``--engine NAME=VALUE`` options, as a dict (each value a Python literal:
    ``drainedGap=True``, ``every=5``; an attribute that names a choice also takes the bare word, ``forceModel=work``,
    which the shell passes without quotes); a pair that is not one, that names no attribute of the table (a typo
    gets the nearest names) or whose value the table's check refuses is a ValueError, or the usage error of the
    script's argparse *parser* when given, so that a script stops before it builds its scene."""
    extra = {}
    for pair in pairs:
        name, sep, value = pair.partition("=")
        try:
            if not sep or not name:
                raise ValueError(f"--engine: expected NAME=VALUE, got {pair!r}")
            if name not in ATTRIBUTES:
                near = difflib.get_close_matches(name, ATTRIBUTES, n=3)
                raise ValueError(f"--engine {name}: the engine has no such attribute"
                                 + (f" (did you mean {', '.join(near)}?)" if near else ""))
            try:
                extra[name] = ast.literal_eval(value)
            except (ValueError, SyntaxError):
                if not isinstance(ATTRIBUTES[name][0], str):
                    raise ValueError(f"--engine {name}: {value!r} is not a Python literal") from None
                extra[name] = value
            ATTRIBUTES[name][2](name, extra[name])
        except ValueError as err:
            if parser is None:
                raise
            parser.error(str(err))
    return extra
