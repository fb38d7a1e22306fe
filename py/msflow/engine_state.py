"""The engine's state saved with the scene, and the engine rebuilt from it after ``O.load``.

``O.save`` keeps C++ state only: :meth:`MeasurementSphereFlowEngine.saveScene` writes the fluid's state into
``O.tags`` first. After ``O.load`` the engine is a plain :yref:`PyRunner` whose command calls
``msflow.engine._run(key)``; that rebuilds the engine from the tag (:func:`restored`) and puts it in the
PyRunner's place in ``O.engines`` as soon as the list may change (:mod:`msflow.engine_list`)."""
import ast
import base64
import io
import math
import uuid

import numpy as np
from yade import O
from yade.wrapper import PyRunner

from . import engine_list

TAG = "msflow:"

#: Engines restored after O.load whose place in O.engines is still their plain PyRunner (engine_list: the
#: list can change only in a step the loop follows with another), with the mark in that PyRunner's command.
_unplaced = {}


def encode(eng):
    """The engine's fluid state as text for O.tags."""
    buf = io.BytesIO()
    core = eng._core
    np.savez(buf, values=np.array([repr(eng._values)]), ballIds=eng._bodies.ballIds, pressures=core.pressures(), vapour=core.vapour(),
             strains=core.volumetricStrains(), reference=core.referencePositions(),
             wallReference=core.referenceWallPositions(), disorder=np.array([core.disorderRatio()]),
             # auto's loading rate compares the walls with these: without them its first judgement after a
             # reload would see a standing cell and could pick lumped, flattening the pressure field
             previousWalls=eng._choice.previousWalls if eng._choice.previousWalls is not None else np.zeros((0, 3)),
             meta=np.array([repr({"mode": eng._mode, "every": eng._every, "lastTime": eng._lastTime,
                                  "updates": eng._updates, "lumped": eng._lumped.state,
                                  # (None, not NaN, before the first constrained update: literal_eval reads no nan)
                                  "cellVolume": None if math.isnan(core.cellVolume()) else core.cellVolume(),
                                  "iterLast": eng.iterLast, "nDone": eng.nDone})]))
    return base64.b64encode(buf.getvalue()).decode("ascii")


def settings(text):
    """The engine's attributes saved in *text*."""
    data = np.load(io.BytesIO(base64.b64decode(text)))
    return ast.literal_eval(str(data["values"][0]))


def apply(eng, text):
    """Give *eng*, just built on the same balls, the fluid state saved in *text*."""
    data = np.load(io.BytesIO(base64.b64decode(text)))
    if not np.array_equal(data["ballIds"], eng._bodies.ballIds):
        raise RuntimeError("MeasurementSphereFlowEngine: the saved fluid state is for other balls")
    core = eng._core
    core.setReference(data["reference"], data["wallReference"])
    core.setPressures(data["pressures"])
    if "vapour" in data.files:  # (scenes saved before cavitation was modelled have none)
        core.setVapour(data["vapour"])
    core.setVolumetricStrains(data["strains"])
    core.setDisorderRatio(float(data["disorder"][0]))
    meta = ast.literal_eval(str(data["meta"][0]))
    eng.__dict__.update(_mode=meta["mode"], _every=meta["every"], _lastTime=meta["lastTime"], _updates=meta["updates"])
    eng._lumped.state = meta["lumped"]
    core.setCellVolume(float("nan") if meta["cellVolume"] is None else meta["cellVolume"])
    if "previousWalls" in data.files and len(data["previousWalls"]):  # (scenes saved before it was kept)
        eng._choice.previousWalls = data["previousWalls"]


def save(eng, path):
    """O.save(path) with the fluid state of *eng* in the scene's tags."""
    O.tags[TAG + eng._key] = encode(eng)
    O.save(path)


def restored(cls, key):
    """After O.load the engine comes back as a plain PyRunner: rebuild it (a *cls*) and its state from O.tags
    (once per load), and put it in the PyRunner's place in O.engines as soon as the list may change."""
    engines = list(O.engines)
    k = next((k for k, e in enumerate(engines) if isinstance(e, PyRunner) and f"_run('{key}')" in e.command), None)
    if k is None:
        raise RuntimeError(f"MeasurementSphereFlowEngine: no engine with key {key} in O.engines")
    runner = engines[k]
    token, eng = _unplaced.get(key, (None, None))
    if token is None or token not in runner.command:  # not restored from this scene yet
        text = O.tags[TAG + key] if (TAG + key) in O.tags.keys() else None
        if text is None:
            raise RuntimeError("MeasurementSphereFlowEngine: its state is not in the scene; save scenes with "
                               "engine.saveScene(path) (O.save alone keeps no Python state)")
        eng = cls(_key=key, label=runner.label, **settings(text))
        eng.iterPeriod, eng.iterLast, eng.nDone = runner.iterPeriod, runner.iterLast, runner.nDone
        eng.__dict__["_pendingState"] = text
        eng._build()
        # YADE hands out a new Python wrapper of a C++ PyRunner at each read: the mark in its command is what
        # tells this scene's runner from a reloaded one
        token = f"  # restored {uuid.uuid4().hex}"
        runner.command += token
        _unplaced[key] = (token, eng)
    eng.iterLast, eng.nDone = runner.iterLast, runner.nDone  # YADE schedules the runner until eng takes its place
    engines[k] = eng
    if engine_list.replace(engines):
        del _unplaced[key]
    return eng
