"""The section on the stability maps (:func:`stability`)."""
import math

from . import facts, figures
from .analysis import wall_stiffness_ratio
from .fmt import f, figdir, image, mode_every, table
from .lookup import main_scene


def stability(data, out):
    """What the statuses mean, the maps, and every cell with its numbers."""
    paths = figures.maps(data, figdir(out))
    limits = facts.divergence(data['map_msflow'] + data['map_flowengine'])
    L = ['## Stability maps\n',
         'Short runs of the %s specimen (%d DEM steps each, one YADE process each) at the fluid modulus times '
         '%s (msflow\'s Ew, FlowEngine\'s K_f). **stable**: finite and bounded; **diverged**: %s (the script\'s '
         'detector: a silent divergence); **error**: the engine stopped with an exception (msflow names the '
         'sphere with a non-finite pressure); **crashed**: the process died (segfault, abort); **timeout**. '
         'msflow rows without `every` use its automatic interval; the label under each status is the mode and '
         'interval msflow used.\n' % (main_scene(data['shear']), data['config']['map_steps'],
                                      ', '.join('%g' % m for m in facts.moduli(data)), _diverged(data, limits))]
    L += [image(p, out) for p in paths]
    rows = [_msflow_row(c) for c in data['map_msflow']] + [_flowengine_row(c) for c in data['map_flowengine']]
    L.append(table(['map', 'method', 'substepping', 'modulus', 'dt', 'status', 'mode/every', 'max |u| [kPa]',
                    'max lateral error [%]', 'fluid / contact wall stiffness', 'ns/ball-step', 'message'], rows) + '\n')
    version = facts.yade_version(data)
    L.append(COLUMNS % (facts.kpa(facts.confining(data)), facts.kpa(facts.confining(data)),
                        'YADE %s\'s' % version if version else 'YADE\'s', facts.engine_default('servoLimit')))
    return '\n'.join(L), paths


def _diverged(data, limits):
    """What the divergence detector of the map runs looked for."""
    items = ['a sample was non-finite', 'a ball moved faster than %g m/s' % limits['max_speed']]
    if limits.get('stress_factor'):
        items.append('|u| or p\' exceeded %g x %s' % (limits['stress_factor'], facts.kpa(facts.confining(data))))
    return ', '.join(items[:-1]) + ', or ' + items[-1]


def _measured(c):
    """The columns of a map cell from its largest pressure on."""
    return [f(c.get('max_abs_u', math.nan) / 1e3, '%.3g'), f(100 * (c.get('lateral_error') or math.nan), '%.3g'),
            stiffness_ratio_text(c),
            f(c.get('ns_per_ball_step'), '%.0f'), c.get('message', '')[:90]]


def stiffness_ratio_text(c):
    """The fluid over the contact stiffness of a map cell's side wall, '-' if not measured."""
    ratio = wall_stiffness_ratio(c)
    return '-' if ratio is None else f(ratio, '%.3g')


def _msflow_row(c):
    return ['msflow', c['label'].replace('msflow ', ''), c['substepping'], 'x%g' % c['modulus'], 'x%g' % c['dt'],
            c['status'], mode_every(c)] + _measured(c)


def _flowengine_row(c):
    fluid = c['method']['kind'] == 'flowengine'
    return ['FlowEngine' if fluid else 'dry', c['label'], '', 'x%g' % c['modulus'] if fluid else '-', 'x%g' % c['dt'],
            c['status'], ''] + _measured(c)


COLUMNS = (
    '*max lateral error*: the largest |sigma_3 - %s| / %s of the total lateral wall stress over the '
    'samples: a run can stay finite and still lose its boundary condition (the controller cannot hold the '
    'total stress against a stiff fluid). *fluid / contact wall stiffness*: when the four side walls (area A '
    'each) move together, each feels the closed cell\'s fluid as a spring Ew A (4 A) / V (K_f / n in place of '
    'Ew for FlowEngine), while the `TriaxialStressController` that moves them estimates a wall\'s stiffness '
    'from its loaded contacts only (sum of kn, measured at the start of each run; %s controller '
    'has no fluid term). Its servo step then overshoots, and when the skeleton liquefies the contact '
    'stiffness collapses and the walls swing. msflow checks this ratio at its first update and stops with a '
    'RuntimeError above `servoLimit` (default %g, `msflow.servo_check`).\n')
