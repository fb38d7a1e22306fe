"""The seepage problem of :mod:`msflow.seepage` in YADE: :mod:`msflow.oedometer_scene`'s column compressed at an
imposed uniform rate, drained at its top wall, with any fluid engine (``scripts/analytic_suite.py``, case
'seepage')."""
import time

from yade import O

from . import oedometer_scene as scene
from .seepage import RHO_W, G, steadyMean


def impose(tsc, rate):
    """Hold every body of the column of *tsc* and give the balls and the top wall the velocities of a uniform
    compression at *rate* [1/s] towards the bottom wall (the controller stops). Returns the height [m]."""
    tsc.dead = True
    bottom = O.bodies[tsc.wall_bottom_id].state.pos[1] + 0.5 * scene.THICKNESS
    for b in O.bodies:
        b.state.blockedDOFs = "xyzXYZ"
        b.state.angVel = (0, 0, 0)
        b.state.vel = (0, 0 if b.id == tsc.wall_bottom_id else -rate * (b.state.pos[1] - bottom), 0)
    # the wall's inner face, not its centre, keeps the affine field's speed
    O.bodies[tsc.wall_top_id].state.vel = (0, -rate * (O.bodies[tsc.wall_top_id].state.pos[1] - 0.5 * scene.THICKNESS
                                                        - bottom), 0)
    return scene.height(tsc)


def run(attach, stiffness, timeFactor=2.0, steps=20000, strain=1e-4, readings=80):
    """Compress the column in the scene to *strain* in *steps* DEM steps, with the permeability that brings T to
    *timeFactor* at the end for a fluid of *stiffness* M_f [Pa]. *attach*(k) puts the fluid engine into the scene
    with permeability k [m/s] and returns a function that reads its mean pressure [Pa]. Returns the history
    [(T, mean(u) / u_s)] after each of *readings* equal parts, the permeability, the rate, u_s, O.dt and the
    wall time [s] spent in the DEM steps."""
    tsc = scene.controller()
    h = scene.height(tsc)
    cv = timeFactor * h * h / (steps * O.dt)
    k = cv * RHO_W * G / stiffness
    rate = strain / (steps * O.dt)
    impose(tsc, rate)
    mean = attach(k)
    us = steadyMean(rate, k, h)
    t0, history, running, chunk = O.time, [], 0.0, max(1, steps // readings)
    for _ in range(readings):
        clock = time.time()
        O.run(chunk, True)
        running += time.time() - clock
        history.append(((O.time - t0) * cv / h**2, mean() / us))
    return dict(history=history, permeability=k, rate=rate, steady=us, dt=O.dt, running=running)
