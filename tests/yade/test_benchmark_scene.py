"""The benchmark boxes prepared by radius growth (msflow.benchmark_scene, start 'grown'), as users grow theirs:
the controller reaches the stress with the balls kept in the box, near the paper's radius, at the friction asked."""
import math

from yade import O
from yade.wrapper import Sphere

from msflow.benchmark_scene import GROWN_CLOUD, RADIUS, consolidatedBox


def test_a_grown_box_reaches_the_stress_with_every_ball_inside():
    triax, n = consolidatedBox(300, seed=7, maxSeconds=math.inf, maxSteps=20000, start="grown", friction=0.3)
    balls = [b for b in O.bodies if isinstance(b.shape, Sphere)]
    assert n == len(balls) == 300
    # 20 kPa compressive within 5% (the criterion stops at 1% with an unbalanced force below 0.01; 20,000 steps
    # leave the box still settling, as the benchmark's are)
    assert abs(-triax.meanStress - 2e4) < 0.05 * 2e4, triax.meanStress
    # a growth too fast for the contacts shoots balls through the walls, which leaves the stress at zero
    lo = [O.bodies[triax.wall_left_id].state.pos[0], O.bodies[triax.wall_bottom_id].state.pos[1],
          O.bodies[triax.wall_back_id].state.pos[2]]
    hi = [O.bodies[triax.wall_right_id].state.pos[0], O.bodies[triax.wall_top_id].state.pos[1],
          O.bodies[triax.wall_front_id].state.pos[2]]
    for b in balls:
        assert all(lo[k] < b.state.pos[k] < hi[k] for k in range(3)), b.id
    # the radii grew from the cloud's (0.76 RADIUS) to near RADIUS; the friction is the one asked for
    mean = sum(b.shape.radius for b in balls) / n
    start = RADIUS * (GROWN_CLOUD / 0.58) ** (1 / 3)
    assert 1.15 * start < mean < 1.05 * RADIUS, (mean, start)
    real = [i for i in O.interactions if i.isReal]
    assert real and all(abs(i.phys.tangensOfFrictionAngle - 0.3) < 1e-12 for i in real)
    assert not triax.internalCompaction  # the walls hold the stress from here on
