"""Skempton's B of a box specimen: an isotropic load step, drained (no fluid) and undrained, for
``scripts/skempton_check.py`` and ``scripts/analytic_suite.py``.

The box's six walls keep their total stress, raised by *dsig* at once; the cell is closed. Undrained, the
fluid takes the share B of the step. For a closed cell whose pressure follows its volume,

    msflow, paper law:  u = -Ew eps_v            ->  B = 1 / (1 + K_skel / Ew)
    FlowEngine:         u = -(K_f / n) eps_v     ->  B = 1 / (1 + n K_skel / K_f)

with K_skel = dsig / eps_v of the same step dry (the skeleton's bulk modulus). Balls that touch nothing
(rattlers) carry no load; with them free their flight is read as strain (doc/method.md section 8), so a
step can hold them.
"""
from yade import O

from . import comparison_methods

#: The scene saved by :func:`save` and loaded again before every step.
TMP = "skempton"


def save():
    """Keep the scene as the start of every step."""
    O.saveTmp(TMP)


def hold_rattlers(ball_ids):
    """Block the balls of *ball_ids* that touch nothing, and stop them."""
    for i in ball_ids:
        if not any(j.isReal for j in O.bodies[i].intrs()):
            O.bodies[i].state.blockedDOFs = "xyzXYZ"
            O.bodies[i].state.vel = O.bodies[i].state.angVel = (0, 0, 0)


def _attach(cell, ball_ids, method):
    """msflow (a dict of its attributes) or FlowEngine ({'kind': 'flowengine', ...}) in the scene, as
    :func:`msflow.comparison_methods.attach_fluid` puts them."""
    method = dict(method) if "kind" in method else dict(method, kind="msflow")
    n0 = comparison_methods.porosity(cell, ball_ids)
    return comparison_methods.attach_fluid(method, cell.wall_ids, cell.thickness, n0)


def load_step(cell, ball_ids, held, method=None, servo=False, dsig=2000.0, steps=30000, samples=6):
    """The step on the saved scene: (box strain, [mean pressure after each of *samples* equal parts], fluid
    engine or None). *method*: None (dry), msflow's attributes, or a FlowEngine method dict; *held*: hold the
    rattlers; *servo*: msflow's fluid-aware servo instead of the plain controller."""
    O.loadTmp(TMP)
    if held:
        hold_rattlers(ball_ids)
    tsc = cell.controller()
    fluid = _attach(cell, ball_ids, method) if method else None
    kind = {"kind": method.get("kind", "msflow")} if method else None
    if servo:
        cell.fluid_servo()
    O.run(1, True)
    v0 = cell.volume()
    tsc.goal1 = tsc.goal2 = tsc.goal3 = tsc.goal1 - dsig
    history = []
    for _ in range(samples):
        O.run(steps // samples, True)
        history.append(round(comparison_methods.mean_pressure(kind, fluid, cell), 1) if fluid else 0.0)
    return (v0 - cell.volume()) / v0, history, fluid
