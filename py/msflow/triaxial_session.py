"""What a triaxial run shows in a YADE session: live :mod:`yade.plot` curves, balls coloured by their pore
pressure in the 3D view, and what to type at the prompt.

Nothing here changes the simulation: it reads rows that :class:`msflow.triaxial.Run` measured and the
engine's pressures, and writes plot data and ball colours.
"""
import math

#: yade.plot's data names, their rows' sources and their axis labels. Stresses in kPa, strain in %.
PLOT_DATA = {'eps_a': ('axial_strain', 100.0, 'axial strain [%]'),
             'q': ('deviator_stress', 1e-3, "q [kPa]"),
             'u': ('pore_pressure', 1e-3, 'u [kPa]'),
             'p_eff': ('mean_effective_stress', 1e-3, "p' [kPa]")}


def plot_setup():
    """Curves :func:`yade.plot.plot` draws: q, u and p' against the axial strain, and the effective stress
    path (q against p'). Clears data an earlier run of the session left."""
    from yade import plot
    plot.reset()
    plot.plots = {'eps_a': ('q', 'u', 'p_eff'), 'p_eff': ('q',)}
    plot.labels = {name: label for name, (_, _, label) in PLOT_DATA.items()}


def plot_row(row):
    """Feed one history row to :mod:`yade.plot` (live curves while the scene runs)."""
    from yade import plot
    plot.addData(**{name: scale * row[key] for name, (key, scale, _) in PLOT_DATA.items()})


def pressure_colour(u, scale):
    """RGB in [0, 1] for pore pressure *u* [Pa]: white at 0, full red at +scale and above, full blue at -scale
    and below (suction). Loose specimens go red as they liquefy, dense ones blue as they dilate."""
    if not (math.isfinite(u) and scale > 0):
        return (0.5, 0.5, 0.5)  # grey: no pressure to show
    s = max(-1.0, min(1.0, u / scale))
    return (1.0, 1.0 - s, 1.0 - s) if s >= 0 else (1.0 + s, 1.0 + s, 1.0)


def colour_balls(fluid, ball_ids, scale):
    """Colour each ball of *ball_ids* by its measurement sphere's pore pressure (:func:`pressure_colour`)."""
    from yade import O
    u = fluid.pressures()
    for i in ball_ids:
        O.bodies[i].shape.color = pressure_colour(float(u[i]), scale)


def has_display():
    """True where YADE runs with a display (the 3D view can open)."""
    import yade.runtime
    return bool(getattr(yade.runtime, 'hasDisplay', False))


def exits_after_script():
    """True when YADE was started with ``-x`` (it exits when the script ends) or outside YADE's launcher."""
    import yade.runtime
    opts = getattr(yade.runtime, 'opts', None)
    return opts is None or bool(getattr(opts, 'exitAfter', True))


def hints(run, paused):
    """Text printed before the prompt: how to run (if *paused*), inspect and plot the test."""
    lines = []
    if paused:
        lines.append("The scene is built and paused at the start of the shear: O.run() (or the controller's play "
                     "button, F12) runs it to %g %% axial strain, where it pauses and writes its results to %s."
                     % (100 * run.args.strain, run.out))
    else:
        lines.append('The scene is alive at the end of the test: O.run() shears on (not recorded), '
                     'O.step() one step.')
    if run.fluid is not None:
        lines.append("fluid (the engine, by its label): fluid.meanPressure(), fluid.pressures(), fluid.wallForce(id), "
                     "fluid.diagnostics(), fluid.timers()")
    lines.append("run.history.column('pore_pressure') (any history.csv column), run.cell (the cell: "
                 "run.cell.strains(), run.cell.wall_stresses()), run.summary (after the end)")
    lines.append("plot.plot(): q, u, p' against axial strain and the stress path, live while the scene runs (F8)")
    if has_display():
        lines.append('yade.qt.View(): the balls are coloured by pore pressure (red +, blue -, white 0, scale '
                     '+-%g kPa)' % (run.confining / 1e3))
    return '\n'.join('  ' + line for line in lines)
