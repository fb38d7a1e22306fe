"""The section on scaling (:func:`scaling`): cost per ball-step on dry benchmark boxes of several sizes."""
import math

from . import facts, figures
from .analysis import dry_cost, over, per_ball_step_ns
from .fmt import f, figdir, image, mode_every, table

SPLIT = ('gather', 'core', 'scatter')


def scaling(data, out):
    """How the boxes were made and measured, the figure, and every measurement with where its time went."""
    path = figures.scaling(data, figdir(out))
    rows = [_row(s, r, dry_cost(s['runs'])) for s in data['scaling'] for r in s['runs']]
    first = data['scaling'][0] if data['scaling'] else {}
    p3 = facts.kpa(facts.scaling_box(first, 'confining'))
    L = ['## Scaling\n',
         'Dry benchmark boxes (`msflow.benchmark_scene.consolidatedBox`: a relaxed random packing loaded by the walls '
         'towards %s for at most %d steps, then sheared at %g m/s with the side walls at %s%s; the contacts per ball '
         'are in the table); the cost is measured over the steps given after a %d-step warm-up, with YADE\'s engine '
         'timing on for every method. These are cost measurements: msflow runs with its servo check off '
         '(`servoLimit=0`), because a box loaded for a bounded number of steps can stop with few loaded wall '
         'contacts, which the check counts against it, and a swinging servo then agitates the packing (see the '
         'collider and rebuild columns). The same comparison at 2,000, 20,000 and 100,000 balls, each method timed '
         'in turns against the dry run of the same state, on YADE\'s 1 and 2 threads and against the issue\'s '
         'targets, is `doc/scaling.md` (`scripts/benchmark_scale.py`); this section keeps its own boxes and runs '
         'because the targets and the verdict below read them.\n'
         % (p3, data['config']['scaling_consolidate_steps'], facts.scaling_box(first, 'velocity'), p3,
            _solid_fractions(data['scaling']), facts.scaling_box(first, 'warmup')),
         image(path, out),
         table(['balls', 'steps', 'p at start [kPa]', 'contacts per ball', 'method', 'status', 'ns/ball-step', 'x dry',
                'mode/every', 'msflow gather, core, scatter [ns/ball-step]', 'collider [ns/ball-step]',
                'FlowEngine [ns/ball-step]'], rows) + '\n',
         '*p at start*: mean wall stress when the consolidation stopped (%s is the target). The collider column is '
         'YADE\'s `InsertionSortCollider` time: it rises when balls move far enough to need a new sort, so a large '
         'value in a fluid run against the dry one means the fluid forces are agitating the packing; *rebuilds* '
         'counts the timed updates at which the core rebuilt all its neighbour lists, *local* those at which it '
         'searched again around the few balls that had moved half the skin (doc/method.md, section 1).\n' % p3]
    return '\n'.join(L), [path]


def _solid_fractions(boxes):
    """'; solid fraction ... when the shear starts' of the boxes that recorded it, '' if none did."""
    known = [s for s in boxes if s.get('solid_fraction')]
    if not known:
        return ''
    return '; solid fraction %s when the shear starts' % ', '.join(
        '%.3f (%d balls)' % (s['solid_fraction'], s['balls']) for s in known)


def _row(s, r, dc):
    """A measurement *r* on the box *s*, whose dry run cost *dc*."""
    c = r.get('ns_per_ball_step')
    eng = r.get('engines_ns') or {}
    per = (s.get('steps') or 1) * s['balls']
    return [s['balls'], s.get('steps', ''), f(s.get('mean_stress', math.nan) / 1e3, '%.1f'),
            f(s.get('contacts_per_ball', math.nan), '%.1f'), r['label'], r.get('status', 'ok'), f(c, '%.0f'),
            f(over(c, dc), '%.2f'), mode_every(r), _split(s, r),
            f(eng.get('InsertionSortCollider', math.nan) / per, '%.0f'), f(eng.get('flow', math.nan) / per, '%.0f')]


def _split(s, r):
    """msflow's gather, core and scatter time, and the core's neighbour-list rebuilds."""
    t = r.get('timers') or {}
    sh = ''
    if t and s.get('steps'):
        sh = ', '.join('%s %.0f' % (k, per_ball_step_ns(t[k], s['steps'], s['balls'])) for k in SPLIT)
    if (r.get('core_updates') or 0) > 0:  # rebuilds over the core's updates (a mode switch restarts its count)
        sh += '; rebuilds %d, local %d of %d updates' % (r['membership_rebuilds'], r.get('local_rebuilds', 0),
                                                           r['core_updates'])
    return sh
