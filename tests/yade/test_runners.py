"""YADE tests of msflow.runners, the way a PyRunner's command reaches its Python object: found by key, kept
through O.saveTmp/O.loadTmp, forgotten with its scene, never another scene's object under a label used again,
and the commands of scenes saved before it (by label, through msflow.cells.REGISTRY)."""
import gc

import pytest
from yade import O, Vector3
from yade.wrapper import PyRunner

from msflow import cells, runners, specimen

pytestmark = pytest.mark.filterwarnings('ignore::DeprecationWarning')


class Counter(object):
    def __init__(self):
        self.n = 0

    def tick(self):
        self.n += 1


def _counter_scene():
    """A fresh scene whose only engine is a PyRunner counting its calls; returns (counter, key)."""
    O.reset()
    c, key = Counter(), runners.new_key('counter')
    O.engines = [PyRunner(command=runners.command(c, key, 'tick'), iterPeriod=1, initRun=True)]
    return c, key


def _box():
    """A small box specimen (60 balls, not consolidated: the servo only has to move its walls) on msflow's servo."""
    spec = specimen.prepare('box', 'loose', seed=1, n_balls=60, max_steps=500)
    spec.cell.fluid_servo()
    return spec.cell


def _wall_speeds(cell):
    return [O.bodies[i].state.vel.norm() for i in cell.wall_ids]


def test_an_object_is_found_through_its_command():
    c, key = _counter_scene()
    assert runners.get(key) is c and repr(key) in O.engines[0].command
    O.run(3, True)
    assert c.n == 3


def test_keys_are_unique_for_one_label():
    assert runners.new_key('boxcell') != runners.new_key('boxcell')


def test_after_a_reset_and_a_new_registration_the_old_object_is_forgotten():
    old, key = _counter_scene()
    O.reset()
    assert runners.get(key) is old  # nothing registered since: nothing forgotten yet
    _counter_scene()
    assert not runners.registered(key)
    with pytest.raises(runners.Forgotten, match='cells.restore'):
        runners.get(key)


def test_an_object_not_yet_in_the_engines_stays_while_its_scene_lives():
    c, key = _counter_scene()
    waiting, wkey = Counter(), runners.new_key('waiting')
    cmd = runners.command(waiting, wkey, 'tick')  # its PyRunner is made but not yet in O.engines
    runners.command(Counter(), runners.new_key('other'), 'tick')
    assert runners.get(wkey) is waiting and runners.get(key) is c
    O.engines = O.engines + [PyRunner(command=cmd, iterPeriod=1, initRun=True)]
    O.run(2, True)
    assert waiting.n == 2


def test_after_saveTmp_and_loadTmp_the_servo_still_runs():
    cell = _box()
    key, walls = cell.key, list(cell.wall_ids)
    del cell  # the scene's PyRunner is all that names the cell now
    gc.collect()
    O.saveTmp('runners-reload')
    O.run(20, True)
    O.loadTmp('runners-reload')
    runners.command(Counter(), runners.new_key('later'), 'tick')  # a registration in the loaded scene
    calls = runners.get(key)._calls
    for i in walls:
        O.bodies[i].state.vel = Vector3(0, 0, 0)
    O.run(5, True)
    assert runners.get(key)._calls == calls + 5
    assert max(O.bodies[i].state.vel.norm() for i in walls) > 0


def test_a_label_used_again_in_a_new_scene_does_not_reach_the_old_scene():
    a = _box()
    info_a = a.info()
    O.saveTmp('runners-scene-a')
    b = _box()  # O.reset, and a cell of the same label in the new scene
    assert b.label == a.label and b.key != a.key and runners.get(b.key) is b
    calls_b = b._calls
    O.loadTmp('runners-scene-a')
    with pytest.raises(RuntimeError):  # scene a's servo: its cell was forgotten, and b is not taken for it
        O.run(2, True)
    assert b._calls == calls_b
    restored = cells.restore(info_a)
    assert restored.key == a.key and runners.get(a.key) is restored
    O.run(5, True)
    assert restored._calls > 0 and b._calls == calls_b


def test_a_scene_saved_before_runners_reaches_its_cell_by_label_after_restore():
    cell = _box()
    servo = [e for e in O.engines if e.label == cell.label + '_servo'][0]
    servo.command = "import sys; sys.modules['msflow.cells'].REGISTRY[%r].box_servo()" % cell.label
    info = cell.info()
    del info['key']
    O.saveTmp('runners-legacy')
    O.loadTmp('runners-legacy')
    legacy = cells.restore(info)
    assert legacy.key == cell.label and cells.REGISTRY[cell.label] is legacy
    for i in legacy.wall_ids:
        O.bodies[i].state.vel = Vector3(0, 0, 0)
    O.run(5, True)
    assert legacy._calls > 0 and max(_wall_speeds(legacy)) > 0
