"""The Python objects that :yref:`PyRunner` commands call, found by key.

A :yref:`PyRunner` keeps only its command string: a scene saved and loaded again (``O.saveTmp`` /
``O.loadTmp``, ``O.save`` / ``O.load``) comes back with plain PyRunners, whose commands must still reach the
Python object they drive (a cell's servo, a recorder). :func:`command` registers an object under a key and
returns the command that calls one of its methods by that key; :func:`get` is what the command calls::

    key = runners.new_key('cylcell')
    O.engines = O.engines + [PyRunner(command=runners.command(cell, key, 'servo'), iterPeriod=4)]

Keys are unique (:func:`new_key`), so a label used again in another scene gets a key of its own and a
reloaded scene never drives the other scene's object.

An object stays registered as long as its scene may run it. Each registration first forgets the objects
that were registered in another scene and whose key no PyRunner in ``O.engines`` names (scenes are told apart
by a token in ``O.tags``, which ``O.saveTmp`` and ``O.save`` keep and ``O.reset`` clears). So an object lives
as long as its scene's engines name it, through ``O.loadTmp`` too; one registered in the current scene whose
PyRunner is not in ``O.engines`` yet stays; after ``O.reset`` (or the load of another scene) the next
registration takes the old scene's objects away. A weak registry would lose them at the first
``O.loadTmp``: the PyRunner loaded is a plain C++ one, and nothing holds the Python object then.

A command whose key was forgotten (a scene saved with ``O.saveTmp``, replaced, and loaded again after another
registration; a scene saved to a file, loaded in a new process) raises :class:`Forgotten`: the object is to
be rebuilt and registered again under its key (:func:`register`); :func:`msflow.cells.restore` does it for a
cell from its ``info()``, and :func:`msflow.specimen.load` for a saved specimen's cell.

:class:`msflow.MeasurementSphereFlowEngine` registers under its key too; its command rebuilds it from ``O.tags``
when the key is forgotten or the engine in ``O.engines`` is no longer the registered one (after a load).
"""
import uuid

from yade import O
from yade.wrapper import PyRunner

#: The tag of ``O.tags`` holding the scene's token.
SCENE_TAG = 'msflow_runners_scene'

_objects = {}
_scenes = {}  # key -> the token of the scene it was registered in


class Forgotten(LookupError):
    """A PyRunner command named a key whose object was forgotten or never registered in this process."""


def new_key(label):
    """A key no other object has: *label* (for the reader of ``O.engines``) and a random suffix."""
    return '%s-%s' % (label, uuid.uuid4().hex[:12])


def _scene():
    if SCENE_TAG not in O.tags.keys():
        O.tags[SCENE_TAG] = uuid.uuid4().hex
    return O.tags[SCENE_TAG]


def _forget_gone(scene):
    commands = [e.command for e in O.engines if isinstance(e, PyRunner)]
    gone = [k for k, s in _scenes.items() if s != scene and not any(repr(k) in c for c in commands)]
    for k in gone:
        del _objects[k], _scenes[k]


def register(obj, key):
    """Register *obj* under *key* (replacing what was there: the object rebuilt after a load takes its
    predecessor's key), after forgetting the objects of scenes that are gone."""
    scene = _scene()
    _forget_gone(scene)
    _objects[key], _scenes[key] = obj, scene


def command(obj, key, method):
    """Register *obj* under *key* and return the PyRunner command that calls ``obj.<method>()``."""
    register(obj, key)
    return "__import__('msflow.runners', fromlist=['get']).get(%r).%s()" % (key, method)


def get(key):
    """The object registered under *key*; :class:`Forgotten` if there is none."""
    try:
        return _objects[key]
    except KeyError:
        raise Forgotten('msflow.runners: no object under key %r in this process: its scene was replaced (O.reset, '
                        'O.load) and another registered since, or the scene was loaded from a file. Rebuild it and '
                        'register it again under this key: msflow.cells.restore(info) for a cell (its info(); '
                        'msflow.specimen.load(path) does it for a saved specimen)' % (key,)) from None


def registered(key):
    """True if an object is registered under *key*."""
    return key in _objects
