"""Skempton's B of the paper's loose box specimen, drained and undrained, per engine mode.

    yade -n -x scripts/skempton_check.py

A 2 kPa isotropic load step on the consolidated box (185 balls, six walls, 20 kPa) is applied three ways:
without fluid, to measure the skeleton's bulk modulus K; with a lumped cell; and with the full coupled
method at every = 1, 5 and 20, with and without the cell-volume constraint. For each the script prints the box strain, the mean pore pressure and B
against 1 / (1 + K / Ew), and the pressure history every 5,000 steps. It does all of that twice: with the
rattlers (balls that touch nothing) free, and with them held in every step, as the tests hold them.
"""
import sys

from yade import O
from yade.wrapper import NewtonIntegrator

from msflow import MeasurementSphereFlowEngine, specimen
from msflow.paper import PAPER_FLUID_MODULUS

EW, DSIG, STEPS = PAPER_FLUID_MODULUS, 2000.0, 30000


def hold_rattlers(ball_ids):
    for i in ball_ids:
        if not any(j.isReal for j in O.bodies[i].intrs()):
            O.bodies[i].state.blockedDOFs = "xyzXYZ"
            O.bodies[i].state.vel = O.bodies[i].state.angVel = (0, 0, 0)


def load_step(cell, held, **fluid_kw):
    O.loadTmp("skempton")
    if held:
        hold_rattlers(spec.ball_ids)
    tsc = cell.controller()
    fluid = None
    if fluid_kw:
        fluid = MeasurementSphereFlowEngine(label="fluid", verbose=False, **fluid_kw)
        engines = list(O.engines)
        engines.insert([k for k, e in enumerate(engines) if isinstance(e, NewtonIntegrator)][0], fluid)
        O.engines = engines
    O.run(1, True)
    v0 = cell.volume()
    tsc.goal1 = tsc.goal2 = tsc.goal3 = tsc.goal1 - DSIG
    history = []
    for _ in range(STEPS // 5000):
        O.run(5000, True)
        history.append(round(fluid.meanPressure(), 1) if fluid else 0.0)
    return (v0 - cell.volume()) / v0, history


spec = specimen.prepare("box", "loose", seed=1)
O.saveTmp("skempton")
runs = [("lumped", dict(mode="lumped"))]
for every in (1, 5, 20):
    runs.append((f"coupled, every {every}", dict(mode="coupled", every=every)))
    runs.append((f"coupled, every {every}, no cell-volume constraint", dict(mode="coupled", every=every, cellVolumeConstraint=False)))
for held in (False, True):
    print(f"-- rattlers {'held' if held else 'free'}")
    strain, _ = load_step(spec.cell, held)
    k = DSIG / strain
    expected = 1 / (1 + k / EW)
    print(f"drained: box strain {strain:.3g}, K_skel {k:.3g} Pa; expected B = 1/(1 + K/Ew) = {expected:.4f}")
    for label, kw in runs:
        strain, history = load_step(spec.cell, held, **kw)
        print(f"{label:>46}: box strain {strain:.3g}, u {history[-1]:.1f} Pa, B {history[-1] / DSIG:.4f} "
              f"({history[-1] / DSIG / expected:.2f} x expected); u every 5000 steps {history}")
sys.exit(0)
