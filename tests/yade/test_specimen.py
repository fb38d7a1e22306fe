"""YADE tests of msflow specimens, cells and stress measures (run inside YADE, see
tests/yade/run_pytest.py).  Each preparation takes 10-30 s; specimens are shared per module."""

import math

import numpy as np
import pytest
from yade import O, Vector3

from msflow import specimen, specimen_targeting, stress
from msflow.paper import PAPER_NORMAL_STIFFNESS

pytestmark = pytest.mark.filterwarnings('ignore::DeprecationWarning')


def _positions(ids):
    return np.array([O.bodies[i].state.pos for i in ids])


@pytest.fixture(scope='module')
def box():
    """Loose specimen in the box cell (the faster cell to prepare)."""
    return specimen.prepare('box', 'loose', seed=1)


def test_reproducible_from_seed():
    a = specimen.prepare('cylinder', 'loose', seed=11, max_steps=2000)
    pa = _positions(a.ball_ids)
    b = specimen.prepare('cylinder', 'loose', seed=11, max_steps=2000)
    pb = _positions(b.ball_ids)
    c = specimen.prepare('cylinder', 'loose', seed=12, max_steps=2000)
    pc = _positions(c.ball_ids)
    assert a.n_balls == b.n_balls and np.array_equal(pa, pb)
    assert not np.allclose(pa, pc)


def test_target_knob_steps():
    """The void-ratio search (no simulation): first step from the mean slope in sqrt(mu), regula
    falsi inside a bracket, and 'out of reach' once the knob is at a bound on the wrong side."""
    x, why = specimen_targeting.next_knob([(0.6, 0.93)], 1.03, 0.0, 2.0, 0.25)
    assert why is None and x > 0.6
    x, why = specimen_targeting.next_knob([(0.6, 0.93), (1.5, 1.10)], 1.03, 0.0, 2.0, 0.25)
    assert why is None and 0.6 < x < 1.5
    x, why = specimen_targeting.next_knob([(0.02, 0.86), (0.0, 0.85)], 0.80, 0.0, 0.6, 0.25)
    assert x is None and 'out of reach' in why
    x, why = specimen_targeting.next_knob([(0.02, 0.86)], 0.80, 0.0, 0.6, 0.25)
    assert why is None and x == 0.0


def test_the_search_targets_the_measure_it_is_given():
    """The search (no simulation) on a made-up packing whose void ratio inside lies 0.12 below the cell's, rising
    with the friction: aimed at e0_inner 0.80 it stops where the inner value is within tolerance, not the cell's."""
    p = dict(specimen.DEFAULTS, **specimen.PROTOCOLS['dense'])
    p.update(e_target=0.80, e_measure='inner', knob_range=(0.0, 1.0), fallback_rate_factor=3.0)

    def attempt(k, q):
        e_cell = 0.80 + 0.2 * math.sqrt(q['compaction_friction'])
        return None, dict(attempt=k, value=q['compaction_friction'], compaction_rate=q['compaction_rate'],
                          e0=e_cell - 0.12, e0_cell=e_cell, converged=True, total_s=0.0)
    _, attempts, reason = specimen_targeting.search(p, attempt)
    best = specimen_targeting.best_of(attempts, 0.80)
    assert reason == 'within tolerance' and abs(best['e0'] - 0.80) <= p['e_tolerance']
    assert best['e0_cell'] > 0.90
    assert specimen_targeting.record(p, attempts, best, reason)['e_measure'] == 'inner'


def test_explicit_n_balls_disables_targeting():
    sp = specimen.prepare('box', 'loose', seed=1, n_balls=60, max_steps=500)
    assert sp.timings['attempts'] == 1 and 'targeting' not in sp.params


def test_contact_stiffness(box):
    kn_min, kn_max, r_min, r_max = specimen.contact_stiffness_check()
    assert kn_min == pytest.approx(PAPER_NORMAL_STIFFNESS, rel=1e-12)
    assert kn_max == pytest.approx(PAPER_NORMAL_STIFFNESS, rel=1e-12)
    assert r_min == pytest.approx(0.5, rel=1e-12) and r_max == pytest.approx(0.5, rel=1e-12)
    walls = set(box.wall_ids)
    assert any(i.id1 in walls or i.id2 in walls for i in O.interactions if i.isReal)
    assert all(i.phys.tangensOfFrictionAngle == pytest.approx(0.6) for i in O.interactions
               if i.isReal)


def test_box_consolidated(box):
    assert box.converged
    s = box.cell.wall_stresses()
    for k in ('x', 'z', 'top', 'bottom'):
        assert s[k] == pytest.approx(20e3, rel=0.02)
    assert 0.9 < box.e0_cell < 1.2 and box.e0_inner < box.e0_cell
    tg = box.params['targeting']
    assert tg['attempts'][tg['chosen']]['e0_cell'] == pytest.approx(box.e0_cell, abs=1e-12)
    assert tg['within_tolerance'] == (abs(box.e0_cell - 1.03) <= 0.02)


def test_box_love_weber_matches_walls(box):
    lw = stress.love_weber(box.cell.volume(), box.ball_ids)
    s = box.cell.wall_stresses()
    assert stress.mean_stress(lw) == pytest.approx((s['axial'] + 2 * s['lateral']) / 3, rel=0.1)
    # component by component the walls' friction (0.6 after consolidation) makes a difference:
    # side walls carry vertical shear, so sigma_yy of the solid is ~12 % below the platen stress
    assert lw[1, 1] == pytest.approx(s['axial'], rel=0.2)
    inner = stress.love_weber(box.cell.volume(), box.ball_ids, include_walls=False)
    assert stress.mean_stress(inner) < stress.mean_stress(lw)
    z = stress.coordination_number(box.ball_ids)
    assert 3.0 < z < 8.0
    assert stress.max_normal_force(box.ball_ids) > 20e3 * 0.01 ** 2


def test_box_shear_holds_lateral(box):
    box.cell.start_shear(0.01)
    h0 = box.cell.height()
    n = 3000
    O.run(n, True)
    assert h0 - box.cell.height() == pytest.approx(0.01 * n * O.dt, rel=1e-6)
    assert box.cell.wall_stresses()['x'] == pytest.approx(20e3, rel=0.05)
    assert box.cell.strains()[0] > 0


def test_cylinder_consolidate_shear_save_load(tmp_path):
    sp = specimen.prepare('cylinder', 'loose', seed=2)
    c = sp.cell
    assert sp.converged
    tg = sp.params['targeting']
    assert abs(sp.e0_cell - 1.03) <= 0.02 and tg['within_tolerance']
    s = c.wall_stresses()
    for k in ('lateral', 'top', 'bottom'):
        assert s[k] == pytest.approx(20e3, rel=0.02)
    assert c.diameter() == pytest.approx(0.05, rel=0.1) and c.height() == pytest.approx(0.1, rel=0.1)
    lw = stress.love_weber(c.volume(), sp.ball_ids)
    assert stress.mean_stress(lw) == pytest.approx((s['axial'] + 2 * s['lateral']) / 3, rel=0.1)
    # save, reload, and shear the reloaded specimen: top platen at 0.01 m/s, lateral held
    path = str(tmp_path / 'cyl.yade.gz')
    specimen.save(sp, path)
    v0, e0 = c.volume(), sp.e0_cell
    sp2 = specimen.load(path)
    assert sp2.ball_ids == sp.ball_ids and sp2.e0_cell == e0
    assert sp2.cell.volume() == pytest.approx(v0, rel=1e-12)
    c2 = sp2.cell
    c2.start_shear(0.01)
    h0 = c2.height()
    lat = []
    for _ in range(10):
        O.run(1000, True)
        lat.append(c2.lateral_stress())
    assert h0 - c2.height() == pytest.approx(0.01 * 10000 * O.dt, rel=1e-6)
    assert np.mean(lat[3:]) == pytest.approx(20e3, rel=0.05)
    # the extra-force hook enters the servo: with an extra outward force of 10 kPa x area the
    # servo must let the contacts carry only the other 10 kPa
    area = c2.lateral_area()
    c2.extra_lateral_force = lambda: 10e3 * area
    O.run(6000, True)
    assert c2.lateral_contact_force() / area == pytest.approx(10e3, rel=0.25)
    # the same cell after O.loadTmp (as many bodies, new States): its servo must move the new scene's plates
    O.saveTmp('cylinder-reload')
    O.run(100, True)
    O.loadTmp('cylinder-reload')
    for i in c2.plate_ids:
        O.bodies[i].state.vel = Vector3(0, 0, 0)
    O.run(400, True)
    assert max(O.bodies[i].state.vel.norm() for i in c2.plate_ids) > 0


def test_a_grading_curve_gives_balls_within_its_sieves_and_survives_save_and_load(tmp_path):
    spec = specimen.prepare('box', 'loose', seed=1, n_balls=60, psd=([0.008, 0.012], [0, 1]), max_steps=20000)
    d = [2 * O.bodies[i].shape.radius for i in spec.ball_ids]
    assert 0.008 <= min(d) and max(d) <= 0.012 and max(d) - min(d) > 0.002
    path = str(tmp_path / 'graded.yade.gz')
    specimen.save(spec, path)
    assert specimen.load(path).params['psd'] == [[0.008, 0.012], [0.0, 1.0]]


def test_a_replicas_jitter_is_bounded_and_repeats_by_its_seed():
    # comparison_runs.jitter_positions makes the shear ensembles' replicas: every ball moved, by at most the
    # amplitude along each axis, the same offsets for the same seed and others for another.
    from msflow.comparison_runs import jitter_positions
    box = specimen.prepare('box', 'loose', seed=1)  # the module's box: the tests before may have built others
    O.saveTmp('jitter')
    before = _positions(box.ball_ids)
    jitter_positions(box.ball_ids, 1e-9, 3)
    moved = _positions(box.ball_ids) - before
    O.loadTmp('jitter')
    jitter_positions(box.ball_ids, 1e-9, 3)
    again = _positions(box.ball_ids) - before
    O.loadTmp('jitter')
    jitter_positions(box.ball_ids, 1e-9, 4)
    other = _positions(box.ball_ids) - before
    O.loadTmp('jitter')
    assert np.all(np.abs(moved) <= 1e-9 * (1 + 1e-6)) and np.all(np.abs(moved).max(axis=1) > 0)
    np.testing.assert_array_equal(moved, again)
    assert not np.allclose(moved, other, rtol=0, atol=1e-12)


def test_a_box_holds_a_deviator_at_constant_volume():
    # Cell.hold_axial_stress(constant_volume=True), the cyclic test's dry emulation: the top wall holds the side
    # walls' stress plus 2 kPa while the side walls keep the volume, following the top (BoxCell.volume_servo reads
    # the speed the servo gave it). A fresh specimen: the module's box is sheared by the tests above.
    sp = specimen.prepare('box', 'loose', seed=1)
    c = sp.cell
    v0 = c.volume()
    bottom = O.bodies[c.bottom_id].state.pos[1]
    c.hold_axial_stress(lambda t: max(c.lateral_stress() + 2000.0, 0.0), constant_volume=True)
    q = []
    for _ in range(8):
        O.run(1000, True)
        s = c.wall_stresses()
        q.append(s['top'] - s['lateral'])
    # the side walls correct the volume every 4 steps against the top's speed: what is left is the volume one
    # period of the top's motion makes, orders below the strain that 2 kPa makes drained (5e-3 at the 0.4 MPa
    # oedometer modulus measured on a 1,000-ball loose box)
    assert c.volume() == pytest.approx(v0, rel=1e-5)
    assert O.bodies[c.bottom_id].state.pos[1] == bottom
    assert np.mean(q[4:]) == pytest.approx(2000.0, rel=0.2)
