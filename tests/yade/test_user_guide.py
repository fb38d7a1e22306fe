"""Runs every Python block of doc/user-guide.md, in order, in one namespace, and checks what it made."""
import math
import os
import re

import numpy as np
from yade import O

GUIDE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "doc", "user-guide.md")


def test_every_line_of_the_user_guide_runs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    blocks = re.findall(r"```python\n(.*?)```", open(GUIDE).read(), re.S)
    assert len(blocks) >= 5
    ns = {}
    for block in blocks:
        exec(compile(block, GUIDE, "exec"), ns)
    fluid, spec = ns["fluid"], ns["spec"]
    assert fluid.updates > 0 and fluid.chosenMode == "coupled"
    assert np.all(np.isfinite(ns["u"][spec.ball_ids]))
    assert math.isfinite(fluid.meanPressure())
    assert os.path.getsize("pressures.png") > 0 and os.path.getsize("sheared.yade.gz") > 0
    restored = O.engines[[e.label for e in O.engines].index("fluid")]
    assert type(restored).__name__ == "MeasurementSphereFlowEngine" and restored.updates > fluid.updates - 1
