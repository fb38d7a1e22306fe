"""Triaxial cells for msflow specimens: a box of six walls and a cylinder of plates.

Both cells are made of YADE bodies, so YADE's own contact law acts between the balls and the
cell, and both follow the conventions of :mod:`msflow.cell` (axis y, compression positive, total
wall stresses).  :class:`BoxCell` (:mod:`msflow.box_cell`) is driven by YADE's
:yref:`TriaxialStressController`; :class:`CylinderCell` (:mod:`msflow.cylinder_cell`) is a ring of
thin boxes whose radius a Python servo (a :yref:`PyRunner`) adjusts.

This module names the kinds (:data:`KINDS`: what :func:`restore` and :mod:`msflow.specimen` build
from a kind's name) and keeps the names that scripts and saved scenes use (``msflow.cells.BoxCell``,
the PyRunner commands of scenes saved before :mod:`msflow.runners`).
"""
from . import runners
from .box_cell import BoxCell
from .cell import Cell
from .cylinder_cell import CylinderCell

__all__ = ['Cell', 'BoxCell', 'CylinderCell', 'KINDS', 'kind', 'restore', 'REGISTRY']

#: The cell classes by :attr:`Cell.kind`.
KINDS = {c.kind: c for c in (CylinderCell, BoxCell)}


def kind(name):
    """The cell class of kind *name* (a key of :data:`KINDS`)."""
    try:
        return KINDS[name]
    except KeyError:
        raise ValueError('cell must be one of %s, got %r' % (', '.join(repr(k) for k in KINDS), name)) from None


def restore(info):
    """Rebuild the Python cell object described by *info* (from :meth:`Cell.info`) after ``O.load``."""
    return kind(info['kind']).from_info(info)


class _ByKey(object):
    """``REGISTRY[key]``: the object of *key* in :mod:`msflow.runners`.  The PyRunners of scenes saved before
    it call ``sys.modules['msflow.cells'].REGISTRY[label]``, and :func:`restore` registers their cells under
    their label."""

    def __getitem__(self, key):
        return runners.get(key)


REGISTRY = _ByKey()
