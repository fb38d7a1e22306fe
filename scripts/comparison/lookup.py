"""The methods the comparison runs, and how the report finds their runs again.

A *method* is a dict ``{'kind': ..., **options}`` (see :mod:`msflow.comparison_methods`).  A run is found by its
method dict, except for the two controls, which are the same methods run again and are told apart by their
'name': the noise floor by the mark in its label (so that results written before the name settled are still
read), the dry repeat by its whole label.
"""
from msflow.paper import PAPER_FLUID_MODULUS

DRY, CV, AUTO = {'kind': 'dry'}, {'kind': 'cv'}, {'kind': 'msflow'}


def coupled(every, **kw):
    """msflow in coupled mode, updated every *every* DEM steps (0: the automatic interval)."""
    return dict({'kind': 'msflow', 'mode': 'coupled', 'every': every}, **kw)


def flowengine(preset, **kw):
    """YADE's FlowEngine with the settings *preset* of :data:`msflow.comparison_methods.FLOWENGINE_PRESETS`."""
    return dict({'kind': 'flowengine', 'preset': preset}, **kw)


COUPLED_EVERY_1, FLOWENGINE_DEFAULT, FLOWENGINE_FINEST = coupled(1), flowengine('default'), flowengine('finest')

NOISE_MARK = 'noise floor'
#: The noise floor is the same auto run with Ew times this: its distance to auto is the floor below which two
#: runs of this chaotic system cannot be told apart (the report reads the factor from the run's own method).
NOISE_FACTOR = 1.001
# And the dry run again at the end, for the timing noise of the machine.
NOISE = {'kind': 'msflow', 'fluidModulus': PAPER_FLUID_MODULUS * NOISE_FACTOR,
         'name': 'msflow auto, Ew x%g (%s)' % (NOISE_FACTOR, NOISE_MARK)}
DRY_AGAIN = {'kind': 'dry', 'name': 'dry drained (repeat)'}


def find(runs, method):
    """The first of *runs* made with exactly *method*, or None."""
    for r in runs:
        if r.get('method') == method:
            return r
    return None


def noise_run(runs):
    """The noise-floor control among *runs*, or None."""
    return next((r for r in runs if is_noise(r)), None)


def dry_repeat(runs):
    """The repeated dry run among *runs*, or None."""
    return next((r for r in runs if is_dry_repeat(r)), None)


def is_noise(run):
    return NOISE_MARK in run.get('label', '')


def is_dry_repeat(run):
    return run.get('label') == DRY_AGAIN['name']


def has_rows(*runs):
    """Whether every one of *runs* exists and has samples."""
    return all(r and r.get('rows') for r in runs)


def main_scene(shear):
    """The scene of the stability maps: the loose specimen, else the first one."""
    return 'loose' if 'loose' in shear else list(shear)[0]
