"""The verdict (:func:`verdict`): per method, what it resolves, what it costs in the shear runs, where it breaks
on the stability maps, and what it fits."""
from msflow.comparison_methods import FLOWENGINE_PRESETS

from .analysis import map_failures, shear_costs
from .facts import shear_runs
from .fmt import table
from .lookup import AUTO, CV, DRY, coupled, flowengine

#: How the verdict names a map cell's status.
STATUS_WORDS = {'error': 'stops with a clear error'}
#: How many failing map cells the verdict names.
NAMED_FAILURES = 6


def verdict(data, out):
    rows = [
        ['dry drained', 'no pore pressure (drained limit)', _cost(data, DRY), 'n/a',
         'drained tests; the cost floor'],
        ['constant volume', 'incompressible undrained limit only: u from the lateral walls, no fluid modulus, no '
         'flow', _cost(data, CV), 'n/a', 'undrained tests with a stiff fluid; no partial drainage'],
        ['msflow auto', 'the mode the scene needs' + _auto_here(data),
         _cost(data, AUTO), _breaks(data, _is_auto), 'closed cells whose drainage time is far below the loading time'],
        ['msflow coupled', 'per-sphere pressures and Darcy flow between measurement spheres (the paper\'s method)',
         ', '.join('every %d: %s' % (e, _cost(data, coupled(e))) for e in _coupled_every(data)) or 'n/a',
         _breaks(data, _is_coupled), 'partial drainage, drained boundaries, local pressure fields, liquefaction'],
        ['FlowEngine', 'pore-scale pressure per Delaunay pore, implicit flow, compressible fluid',
         ', '.join('%s: %s' % (p, _cost(data, flowengine(p))) for p in _presets(data)) or 'n/a',
         _breaks(data, lambda c: c['method'].get('kind') == 'flowengine'),
         'pore-scale flow, six axis-aligned walls (a box), spheres only'],
    ]
    text = table(['method', 'resolves', 'cost (x dry, shear runs)', 'where it breaks (stability map)', 'fits'], rows)
    chart = ('On problems with an exact answer (Terzaghi, Skempton, Mandel-Cryer, the drainage sweep) each method\'s '
             'error against its cost is [doc/accuracy.md](accuracy.md)\'s chart, where the shear\'s distances '
             'carry their replica spread:\n\n![error against cost](figures/accuracy_vs_cost.png)\n')
    return '\n'.join(['## Verdict\n', text + '\n', chart]), []


#: What each mode of msflow's auto resolves, as the verdict says it.
MODE_WORDS = {'lumped': 'one pressure of the closed cell, u = -Ew eps_v',
              'undrained': 'per-sphere pressures, no flow', 'coupled': 'per-sphere pressures and Darcy flow'}


def _auto_here(data):
    """' (<mode> here: what it resolves)' of the mode auto chose in the shear runs, per scene if they differ."""
    chosen = {state: r.get('chosen_mode') for state, runs in data['shear'].items() for r in runs
              if r.get('method') == AUTO and r.get('chosen_mode')}
    modes = sorted(set(chosen.values()))
    if len(modes) == 1:
        return ' (%s here: %s)' % (modes[0], MODE_WORDS.get(modes[0], modes[0]))
    if modes:
        return ' (here: %s)' % '; '.join('%s in the %s box' % (m, state) for state, m in chosen.items())
    return ''


def _coupled_every(data):
    """The update intervals of the plain coupled runs among the shear runs, in increasing order."""
    return sorted(set(r['method']['every'] for r in shear_runs(data) if r.get('method') == coupled(
        r['method'].get('every'))))


def _presets(data):
    """The FlowEngine presets among the shear runs, in the order of FLOWENGINE_PRESETS."""
    return [p for p in FLOWENGINE_PRESETS if any(r.get('method') == flowengine(p) for r in shear_runs(data))]


def _is_auto(c):
    return c['method'].get('kind') == 'msflow' and c['method'].get('mode', 'auto') == 'auto'


def _is_coupled(c):
    return c['method'].get('kind') == 'msflow' and c['method'].get('mode') == 'coupled'


def _cost(data, method):
    """The range of the method's cost over dry in the shear runs."""
    vals = shear_costs(data, method)
    if not vals:
        return 'n/a'
    lo, hi = '%.2f' % min(vals), '%.2f' % max(vals)
    return lo if lo == hi else '%s-%s' % (lo, hi)


def _breaks(data, pred):
    """The map cells selected by *pred* that failed, the first few named."""
    bad, n = map_failures(data, pred)
    if not bad:
        return 'stable on all %d map cells' % n if n else 'not mapped'
    return '; '.join(_failure(c) for c in bad[:NAMED_FAILURES]) + (' ...' if len(bad) > NAMED_FAILURES else '')


def _failure(c):
    return '%s%s at %sx%g%s' % (STATUS_WORDS.get(c['status'], c['status']),
                               ' (%s)' % c['label'] if c['method'].get('multithread') else '',
                               'dt x%g, modulus ' % c['dt'] if c['dt'] != 1 else 'modulus ', c['modulus'],
                               '' if c.get('substepping', True) else ', no substepping')
