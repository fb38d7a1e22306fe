"""The options of the triaxial scripts (``scripts/triaxial_loose.py``, ``scripts/triaxial_dense.py``;
:mod:`msflow.triaxial`) and their checks: a bad option ends the script with argparse's message before any
specimen is made.
"""
import argparse
import math
import sys

from . import grading
from . import triaxial_session as session
from .paper import PAPER_FLUID_MODULUS

FLUID_MODES = ('coupled', 'undrained', 'lumped', 'auto')
DRY_MODES = ('dry', 'constant-volume')


def parser(state):
    """The argument parser of ``scripts/triaxial_<state>.py``."""
    ap = argparse.ArgumentParser(prog='triaxial_%s.py' % state,
                                 description="Undrained triaxial test on the paper's %s specimen." % state)
    ap.add_argument('--out', default=None, help='output directory (default results/%s)' % state)
    ap.add_argument('--seed', type=int, default=1, help='packing seed (default 1)')
    ap.add_argument('--cell', choices=('cylinder', 'box'), default='cylinder')
    ap.add_argument('--specimen', default=None, help='a specimen.yade.gz saved by an earlier run or by scripts/make_specimens.py '
                                                       '(skips preparation; --cell and --seed are then its own)')
    ap.add_argument('--rRelFuzz', type=float, default=0.0,
                    help="graded balls: radii uniform in r (1 +- rRelFuzz), as YADE's makeCloud (default 0: the paper's equal balls)")
    ap.add_argument('--psd', default=None, metavar='D1,D2,...:F1,F2,...',
                    help="graded balls from a grading curve: sieve diameters [m] and passing mass fractions, as makeCloud's "
                         "psdSizes:psdCumm, e.g. 0.006,0.01,0.014:0,0.5,1")
    ap.add_argument('--mode', choices=FLUID_MODES + DRY_MODES, default='coupled')
    ap.add_argument('--strain', type=float, default=0.20, help='axial strain to reach (default 0.20)')
    ap.add_argument('--velocity', type=float, default=0.01, help='top platen speed [m/s] (default 0.01)')
    ap.add_argument('--fluid-modulus', type=float, default=PAPER_FLUID_MODULUS,
                    help='Ew [Pa] (default: the paper\'s 2.0e6.5)')
    ap.add_argument('--permeability', type=float, default=1e-3, help='k [m/s] (default 1e-3)')
    ap.add_argument('--lateral-friction', type=float, default=0.0,
                    help='friction coefficient between balls and the lateral wall while shearing (default 0: a '
                         'membrane; the paper gives 0.6 for all walls, see doc/validation.md); platens keep 0.6')
    add_fluid_options(ap)
    ap.add_argument('--e0-inner', type=float, default=None, metavar='E',
                    help='prepare the specimen to this void ratio measured more than one ball diameter from every '
                         'wall (e0_inner) instead of the protocol\'s whole-cell e0; the ball count fills the nominal '
                         'cell at E as a whole-cell void ratio (the dense protocol\'s 208 balls for E = 0.80), and the '
                         'friction search may go up to 1.0 with a faster compaction as a last resort (the inner void '
                         'ratio lies about 0.1 below the cell\'s: doc/specimens.md)')
    ap.add_argument('--every', type=int, default=0, help='DEM steps between fluid updates (0: automatic)')
    ap.add_argument('--record', type=float, default=0.001, help='axial strain between history rows')
    ap.add_argument('--progress', type=float, default=0.01, help='axial strain between progress lines')
    ap.add_argument('--vtk', type=float, default=0.02, help='axial strain between VTK files (0: none)')
    ap.add_argument('--no-plots', action='store_true', help='skip the PNG figures')
    ap.add_argument('--interactive', action='store_true',
                    help='build the scene and leave it paused at the YADE prompt (run yade without -x); '
                         'O.run() then runs the test')
    ap.add_argument('--no-colour', dest='colour', action='store_false',
                    help='with a display, do not colour the balls by pore pressure in the 3D view '
                         '(refreshed at every history row)')
    return ap


def add_fluid_options(ap):
    """The options that shape the fluid engine beyond its modulus and permeability (triaxial and cyclic scripts)."""
    ap.add_argument('--force-model', choices=('consistent', 'paper'), default='consistent',
                    help="pore forces: 'consistent' (default; Terzaghi's principle holds) or the paper's area formulas "
                         "(doc/method.md)")
    ap.add_argument('--cavitation-pressure', type=float, default=None, metavar='PA',
                    help='absolute pressure [Pa] at which the pore water cavitates (e.g. 0); needs --back-pressure '
                         '(default: none, the fluid takes any suction, as in the paper)')
    ap.add_argument('--back-pressure', type=float, default=None, metavar='PA',
                    help='absolute pore pressure [Pa] at zero excess pressure (101.3e3: one atmosphere, no back '
                         'pressure applied); used with --cavitation-pressure')
    ap.add_argument('--engine', action='append', default=[], metavar='NAME=VALUE',
                    help='any other attribute of the fluid engine, a Python literal (repeatable), e.g. --engine '
                         'relativeDrag=True')


#: The engine attributes that have options of their own (the --engine pairs may not name them).
OWN_OPTIONS = {'mode': '--mode', 'fluidModulus': '--fluid-modulus', 'permeability': '--permeability',
               'every': '--every', 'forceModel': '--force-model', 'cavitationPressure': '--cavitation-pressure',
               'backPressure': '--back-pressure', 'label': None}


def engine_extra(pairs):
    """The engine attributes of a script's ``--engine NAME=VALUE`` *pairs*, as a dict
    (:func:`msflow.engine_attributes.fromOptions`, which checks names and values); ValueError also for a name with
    an option of its own here (:data:`OWN_OPTIONS`)."""
    from .engine_attributes import fromOptions
    for name in (p.partition('=')[0] for p in pairs):
        if name in OWN_OPTIONS:
            raise ValueError('--engine %s: %s' % (name, 'give %s instead' % OWN_OPTIONS[name] if OWN_OPTIONS[name]
                                                  else 'the scripts name the engine %r' % 'fluid'))
    return fromOptions(pairs)


def check_fluid(args):
    """ValueError for a bad pair of the cavitation options (the engine's own check,
    :func:`msflow.engine_attributes.minimumPressure`, its message naming the options instead of the attributes), or
    for a bad ``--engine`` pair (:func:`engine_extra`). Sets ``args.engine_extra``, the pairs' attributes."""
    from .engine_attributes import minimumPressure
    try:
        minimumPressure(args.cavitation_pressure, args.back_pressure)
    except ValueError as err:
        raise ValueError(str(err).replace('cavitationPressure', '--cavitation-pressure')
                         .replace('backPressure', '--back-pressure')) from None
    args.engine_extra = engine_extra(getattr(args, 'engine', []))


def check(args):
    """Raise ValueError for an option out of its range (the message names the option)."""
    for name in ('strain', 'velocity', 'fluid_modulus', 'record', 'progress'):
        v = getattr(args, name)
        if not (math.isfinite(v) and v > 0):
            raise ValueError('--%s: must be a positive number, got %r' % (name.replace('_', '-'), v))
    if not (math.isfinite(args.lateral_friction) and args.lateral_friction >= 0):
        raise ValueError('--lateral-friction: must be >= 0, got %r' % args.lateral_friction)
    if not (math.isfinite(args.permeability) and args.permeability >= 0):
        raise ValueError('--permeability: must be >= 0, got %r' % args.permeability)
    if args.strain >= 0.5:
        raise ValueError('--strain: %g would squeeze the specimen to less than half its height' % args.strain)
    if args.every < 0:
        raise ValueError('--every: must be >= 0 (0: automatic)')
    if not (math.isfinite(args.rRelFuzz) and 0 <= args.rRelFuzz < 1):
        raise ValueError('--rRelFuzz: must be in [0, 1), got %r' % args.rRelFuzz)
    if args.psd is not None and args.rRelFuzz:
        raise ValueError('--psd and --rRelFuzz: give one grading, not both')
    grading_of(args)  # a malformed --psd stops here, before the specimen is made
    check_fluid(args)
    if args.e0_inner is not None:
        if args.specimen:
            raise ValueError('--e0-inner: prepares a specimen; --specimen loads one (give one of them)')
        if not (math.isfinite(args.e0_inner) and 0.3 < args.e0_inner < 2):
            raise ValueError('--e0-inner: a void ratio in (0.3, 2), got %r' % args.e0_inner)


def preparation_of(args):
    """The specimen's preparation options: its grading, and with --e0-inner the void ratio targeted inside."""
    out = grading_of(args)
    if getattr(args, 'e0_inner', None) is not None:  # (the cyclic script has no --e0-inner)
        out.update(e_target=args.e0_inner, e_measure='inner', knob_range=(0.0, 1.0), fallback_rate_factor=3.0)
    return out


def grading_of(args):
    """The specimen's grading options from --rRelFuzz / --psd (empty: the paper's equal balls)."""
    if args.psd is not None:
        return {'psd': grading.parse_psd(args.psd)}
    return {'size_spread': args.rRelFuzz} if args.rRelFuzz else {}


def parse(ap, argv, check):
    """*argv* (default ``sys.argv[1:]``) parsed by *ap* and checked by *check* (which raises ValueError); a bad
    option ends the script with argparse's message and status 2."""
    args = ap.parse_args(sys.argv[1:] if argv is None else argv)
    try:
        check(args)
        if args.interactive and session.exits_after_script():
            raise ValueError('--interactive: leaves the scene paused at the YADE prompt; run yade without -x')
    except ValueError as e:
        ap.error(str(e))
    return args
