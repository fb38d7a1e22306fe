"""Probe (doc/notes/mpy.md, open question 10): does rebuilding the interactions in a spatial order, one by one,
keeping each contact's shear force, speed up YADE's InteractionLoop as the collider's own remake does?

    yade -n -x doc/notes/interaction_rebuild_probe.py BOX asis       (the interactions as loaded)
    yade -n -x doc/notes/interaction_rebuild_probe.py BOX rebuilt    (made again by utils.createInteraction)

Each prints the InteractionLoop's time per step over 200 steps (after 5), and saves the balls' positions to
/tmp/interaction-probe-MODE.npy for comparing the two runs.
"""
import sys
import time

import numpy as np
from yade import O, utils
from yade.wrapper import InsertionSortCollider, InteractionLoop, Sphere, TriaxialStressController

box, mode = sys.argv[1], sys.argv[2]
O.load(box)
O.engines = [e for e in O.engines if not isinstance(e, TriaxialStressController)]
balls = [b for b in O.bodies if isinstance(b.shape, Sphere)]
next(e for e in O.engines if isinstance(e, InsertionSortCollider)).verletDist = 0.1 * min(b.shape.radius for b in balls)
O.timingEnabled = True
O.run(5, True)
if mode == "rebuilt":
    start = time.perf_counter()
    saved = [(i.id1, i.id2, tuple(i.phys.shearForce)) for i in O.interactions if i.isReal]
    cell = 4 * min(b.shape.radius for b in balls)  # (a grid of 4 radii, by the first body's cell)
    saved.sort(key=lambda s: tuple(int(x // cell) for x in O.bodies[s[0]].state.pos) + (s[0], s[1]))
    O.interactions.clear()
    for id1, id2, shear in saved:
        utils.createInteraction(id1, id2).phys.shearForce = shear
    print(f"probe: made {len(saved)} contacts again in {time.perf_counter() - start:.1f} s", flush=True)
loop = next(e for e in O.engines if isinstance(e, InteractionLoop))
for e in O.engines:
    e.execTime = 0
O.run(200, True)
print(f"probe: {mode}: InteractionLoop {loop.execTime / 200 / 1e6:.2f} ms per step", flush=True)
np.save(f"/tmp/interaction-probe-{mode}.npy", np.array([list(b.state.pos) for b in balls]))
