"""Figures of an undrained triaxial test, as in the reference paper: the effective stress path (its Fig. 5),
pore pressure against axial strain (Fig. 6) and the normal contact force network (Fig. 7).

Every function takes what the run wrote (history.csv as a dict of arrays, contacts_final.csv as an array), so
figures can be redrawn from results without rerunning YADE."""
import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

KPA = 1e-3


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def stress_path(histories, path, title='Effective stress path'):
    """q against p' [kPa] for each (label, history) in *histories*."""
    fig, ax = plt.subplots(figsize=(5, 4.2))
    for label, h in histories:
        ax.plot(h['mean_effective_stress'] * KPA, h['deviator_stress'] * KPA, label=label)
    ax.set_xlabel("mean effective stress p' [kPa]")
    ax.set_ylabel('deviator stress q [kPa]')
    ax.set_xlim(left=0)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend()
    _save(fig, path)


def pore_pressure(histories, path, confining=None, title='Excess pore pressure'):
    """u [kPa] against axial strain [%]; the confining pressure as a dashed line if given."""
    fig, ax = plt.subplots(figsize=(5, 4.2))
    for label, h in histories:
        ax.plot(h['axial_strain'] * 100, h['pore_pressure'] * KPA, label=label)
    if confining is not None:
        ax.axhline(confining * KPA, ls='--', color='grey', lw=0.8, label='confining pressure')
    ax.axhline(0, color='k', lw=0.5)
    ax.set_xlabel('axial strain [%]')
    ax.set_ylabel('excess pore pressure u [kPa]')
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend()
    _save(fig, path)


def deviator(histories, path, title='Deviator stress'):
    """q [kPa] against axial strain [%]."""
    fig, ax = plt.subplots(figsize=(5, 4.2))
    for label, h in histories:
        ax.plot(h['axial_strain'] * 100, h['deviator_stress'] * KPA, label=label)
    ax.set_xlabel('axial strain [%]')
    ax.set_ylabel('deviator stress q [kPa]')
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend()
    _save(fig, path)


def terzaghi(history, path, confining):
    """Mean total stress from the boundary (:func:`msflow.stress.boundary_mean_stress`) against
    p' (contacts) + u, and their difference / confining."""
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(5, 5.5), sharex=True)
    e = history['axial_strain'] * 100
    ax.plot(e, history['boundary_mean_stress'] * KPA, label='total, from the walls')
    ax.plot(e, (history['mean_effective_stress'] + history['pore_pressure']) * KPA, '--',
            label="p' (contacts) + u")
    ax.set_ylabel('mean stress [kPa]')
    ax.legend()
    ax.grid(alpha=0.3)
    bx.plot(e, history['terzaghi_residual'] * 100)
    bx.axhline(10, ls='--', color='grey', lw=0.8)
    bx.axhline(-10, ls='--', color='grey', lw=0.8)
    bx.set_xlabel('axial strain [%]')
    bx.set_ylabel('(p - p\' - u) / confining [%]')
    bx.grid(alpha=0.3)
    _save(fig, path)


def contact_network(contacts, path, title='Normal contact forces', max_width=4.0):
    """Contacts projected on the x-y plane (y is the axial direction), line width proportional to the
    normal force; the largest force is named in the title."""
    fig, ax = plt.subplots(figsize=(3.6, 6))
    c = np.asarray(contacts).reshape(-1, 8)
    fmax = float(c[:, 6].max()) if len(c) else 0.0
    if len(c) and fmax > 0:
        segs = np.stack([c[:, [0, 1]], c[:, [3, 4]]], axis=1)
        widths = max_width * c[:, 6] / fmax
        colors = np.where(c[:, 7][:, None] > 0, [[0.75, 0.2, 0.1, 1.0]], [[0.0, 0.0, 0.0, 1.0]])
        ax.add_collection(LineCollection(segs, linewidths=widths, colors=colors))
        ax.autoscale()
    ax.set_aspect('equal')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y (axial) [m]')
    ax.set_title('%s\nmax %.3g N (walls in red)' % (title, fmax), fontsize=9)
    _save(fig, path)
