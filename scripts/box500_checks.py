"""The figures of doc/method.md section 8 ("In YADE: a box of 500 balls"), measured.

    OMP_NUM_THREADS=1 yade -n -x scripts/box500_checks.py [--only box,iso,consolidation,noise]

The box is the one of tests/yade/test_engine_box.py: the loose protocol with 500 balls,
``specimen.prepare('box', 'loose', seed=1, n_balls=500, scale=2.0)``. It is built once per run (about
35 s of CPU) and reloaded for every case. The whole script takes about 4.5 min of CPU; the doc's figures
come from ``--only box,iso,consolidation`` and ``--only noise`` run side by side. Four parts, each
printing its table's rows in the doc's form:

* box: the specimen (size, porosity, rattlers and their speed, members per measurement sphere);
* iso: undrained isotropic compression at constant strain rate, u over -Ew x the box's strain, per mode,
  with the cell-volume constraint on and off;
* consolidation: one drained wall (the top), t50 over Terzaghi's 0.197 H^2/c for several set-ups, and the
  test's Terzaghi step (constrained modulus, c_v, t50, the mean at T_v = 0.1, 0.2, 0.4);
* noise: a 2 kPa isotropic step, closed and undrained, for 30,000 steps: the spread of the spheres'
  pressures, the rattlers that move, and Skempton's B against 1/(1 + n K/Ew) (porosity law) or
  1/(1 + K/Ew) (paper law), K measured by the same step dry.

With OMP_NUM_THREADS=1 a run repeats exactly; the runs are chaotic (the balls' motion), though, so a
change in the code or the libraries moves the figures by a few per cent.
"""
import argparse
import math
import os
import sys
import time

import numpy as np
from yade import O
from yade.wrapper import NewtonIntegrator

from msflow import MeasurementSphereFlowEngine, engine_list, provenance, specimen
from msflow.paper import PAPER_FLUID_MODULUS

EW = PAPER_FLUID_MODULUS          # the engine's default fluid modulus [Pa]
K, RHO, G = 1e-3, 1000.0, 9.81    # the engine's default permeability [m/s], fluid density, gravity
C = K * EW / (RHO * G)            # consolidation coefficient of a rigid skeleton [m2/s]
PREPARED, REST = "box500-prepared", "box500-rest"
PARTS = ("box", "iso", "consolidation", "noise")


# -- the specimen ------------------------------------------------------------------------------------------------
def build_box():
    """Prepare the test's box and keep two states: as prepared (rattlers flying) and with every ball at rest."""
    spec = specimen.prepare("box", "loose", seed=1, n_balls=500, scale=2.0)
    O.saveTmp(PREPARED)
    for i in spec.ball_ids:
        O.bodies[i].state.vel = O.bodies[i].state.angVel = (0, 0, 0)
    O.saveTmp(REST)
    return spec


def rattlers(spec):
    """Balls that touch nothing (no real interaction): they carry no load."""
    return [i for i in spec.ball_ids if not any(j.isReal for j in O.bodies[i].intrs())]


def hold(ids):
    """Block every degree of freedom of these balls and stop them."""
    for i in ids:
        O.bodies[i].state.blockedDOFs = "xyzXYZ"
        O.bodies[i].state.vel = O.bodies[i].state.angVel = (0, 0, 0)


def ball_volume(spec):
    return sum(4 / 3 * math.pi * O.bodies[i].shape.radius ** 3 for i in spec.ball_ids)


def add_engine(**kw):
    """The fluid engine, before the integrator (so its forces are in this step's)."""
    return engine_list.insert_before(MeasurementSphereFlowEngine(label="fluid", verbose=False, **kw), NewtonIntegrator)


def walls(cell, how):
    """Boundary condition of the box's walls: 'held' (all six strain-controlled at rate 0), 'oedometric'
    (x, z held, platens under stress control) or 'stress' (all six keep their stress, as prepared)."""
    tsc = cell.controller()
    if how == "held":
        tsc.stressMask = 0
        tsc.goal1 = tsc.goal2 = tsc.goal3 = 0.0
    elif how == "oedometric":
        tsc.stressMask = 2
        tsc.goal1 = tsc.goal3 = 0.0
    elif how == "stress":
        tsc.stressMask = 7
    else:
        raise ValueError(how)
    return tsc


def speeds(ids):
    return np.array([O.bodies[i].state.vel.norm() for i in ids])


def part_box(spec):
    O.loadTmp(PREPARED)
    cell = spec.cell
    lo, hi = cell.bounds()
    n = 1 - ball_volume(spec) / cell.volume()
    free = rattlers(spec)
    v = speeds(free)
    fluid = add_engine(mode="undrained")
    O.run(1, True)
    members = fluid.diagnostics()["meanMembers"]
    radius = fluid.sphereFactor * O.bodies[spec.ball_ids[0]].shape.radius
    # A member moving by delta strains a sphere of ~13 members by about delta / (10 R): the size of the
    # pressure that 10 um of rattler motion makes.
    du = EW * 1e-5 / (10 * radius)
    phi = 1 - n
    density = O.bodies[spec.ball_ids[0]].material.density
    # Darcy drag would stop a ball moving through the fluid in tau = m k phi / (V_ball n rho_w g).
    tau = density * K * phi / (n * RHO * G)
    print(f"box: {hi[0] - lo[0]:.4f} x {hi[1] - lo[1]:.4f} x {hi[2] - lo[2]:.4f} m, porosity {n:.3f}, "
          f"{len(free)} of {len(spec.ball_ids)} balls touch nothing ({100 * len(free) / len(spec.ball_ids):.0f}%), "
          f"fastest at {100 * v.max():.1f} cm/s after preparation; {members:.1f} members per measurement sphere "
          f"(R = {1e3 * radius:.0f} mm); Ew x 10 um / (10 R) = {du:.0f} Pa; dt {O.dt:.3g} s; "
          f"Darcy drag time tau {1e3 * tau:.2f} ms ({tau / O.dt:.0f} steps)", flush=True)


# -- 1. undrained isotropic compression ---------------------------------------------------------------------------
def iso_ratios(spec, rate=0.1, steps=4000, **kw):
    """All six walls strain-controlled at -rate per axis, closed: u / (-Ew eps_v) at the first fluid update
    after each quarter. The strain is the box's at that update (the volume before the step it ran in): the
    pressure is held between updates, so a strain read a few steps later would count the interval's lag."""
    O.loadTmp(REST)
    cell = spec.cell
    tsc = walls(cell, "held")
    fluid = add_engine(**kw)
    O.run(1, True)
    v0, start = cell.volume(), O.iter
    tsc.goal1 = tsc.goal2 = tsc.goal3 = -rate
    ratios = []
    for quarter in range(1, 5):
        O.run(start + quarter * steps // 4 - O.iter, True)
        while True:
            before = cell.volume()
            O.run(1, True)
            if fluid.iterLast == O.iter - 1:
                break
        strain = (before - v0) / v0
        ratios.append(fluid.meanPressure() / (-EW * strain))
    return ratios, strain, fluid.chosenEvery


def part_iso(spec):
    rows = {}
    for mode in ("lumped", "undrained", "coupled"):
        for constraint in ((True,) if mode == "lumped" else (True, False)):
            t = time.time()
            ratios, strain, every = iso_ratios(spec, mode=mode, cellVolumeConstraint=constraint)
            rows[mode, constraint] = ", ".join(f"{r:.3f}" for r in ratios)
            print(f"iso {mode}, constraint {'on' if constraint else 'off'}: every {every}; after 4,000 steps "
                  f"volume loss {-100 * strain:.3f}%, Ew eps_v {-EW * strain / 1e3:.1f} kPa; u/(-Ew eps_v) "
                  f"{rows[mode, constraint]} ({time.time() - t:.0f} s)", flush=True)
    print("| mode | constraint on | constraint off |\n|---|---|---|")
    for mode in ("lumped", "undrained", "coupled"):
        print(f"| {mode} | {rows[mode, True]} | {rows.get((mode, False), '-')} |")


# -- 2. consolidation with a drained top wall ---------------------------------------------------------------------
def terzaghi_mean(T):
    """Mean excess pressure over its initial value, one drained face, time factor T = c t / H^2."""
    return sum(2 / m**2 * math.exp(-m * m * T) for m in (math.pi * (2 * j + 1) / 2 for j in range(200)))


def consolidate(spec, start, how, u0, constraint=True, rigid=False, every=5, duration=1.0):
    """Drained top wall, pressures set to u0 (no load step), run for duration x H^2/c. Returns t50 over
    0.197 H^2/c (None if the mean never halves), the mean's extremes over u0 (in Pa if u0 = 0), and the
    largest gap [Pa] between the mean and Terzaghi's curve."""
    O.loadTmp(start)
    cell = spec.cell
    walls(cell, how)
    if rigid:
        hold(spec.ball_ids)
    fluid = add_engine(mode="coupled", drainedWalls=[cell.top_id], every=every, cellVolumeConstraint=constraint)
    O.run(1, True)
    fluid.setPressures(u0)
    scale, t0 = cell.height() ** 2 / C, O.time
    unit = u0 if u0 else 1.0
    half, lo, hi, gap = None, math.inf, -math.inf, 0.0
    while O.time - t0 < duration * scale:
        O.run(100, True)
        T, u = (O.time - t0) / scale, fluid.meanPressure()
        lo, hi = min(lo, u / unit), max(hi, u / unit)
        gap = max(gap, abs(u - u0 * terzaghi_mean(T)))
        if half is None and u0 and u < 0.5 * u0:
            half = T / 0.197
    return half, lo, hi, gap


def constrained_modulus(spec, dsig):
    """The skeleton's constrained modulus M: the same step on the platens, dry, lateral walls held."""
    O.loadTmp(REST)
    cell = spec.cell
    tsc = walls(cell, "oedometric")
    h0 = cell.height()
    tsc.goal2 -= dsig
    O.run(5000, True)
    return dsig / ((h0 - cell.height()) / h0)


def terzaghi_step(spec, dsig=1e4):
    """The test's case: oedometric, platens' total stress raised by dsig at t = 0 and the fluid carrying it
    all (setPressures(dsig)), drained at the top. t50 over 0.197 H^2/c_v and the mean at T_v = 0.1, 0.2, 0.4."""
    modulus = constrained_modulus(spec, dsig)
    cv = K / (RHO * G * (1 / EW + 1 / modulus))
    O.loadTmp(REST)
    cell = spec.cell
    tsc = walls(cell, "oedometric")
    fluid = add_engine(mode="coupled", drainedWalls=[cell.top_id], every=5)
    O.run(1, True)
    fluid.setPressures(dsig)
    tsc.goal2 -= dsig
    scale, t0 = cell.height() ** 2 / cv, O.time
    half, samples = None, {}
    while O.time - t0 < 0.45 * scale:
        O.run(50, True)
        T, u = (O.time - t0) / scale, fluid.meanPressure() / dsig
        if half is None and u < 0.5:
            half = T / 0.197
        for Tc in (0.1, 0.2, 0.4):
            if Tc not in samples and T >= Tc:
                samples[Tc] = (T, u)
    return modulus, cv, half, samples


def part_consolidation(spec):
    O.loadTmp(REST)
    h = spec.cell.height()
    print(f"consolidation: H {h:.4f} m, c {C:.3f} m2/s, H^2/c {h * h / C:.4f} s = {h * h / C / O.dt:.0f} steps",
          flush=True)
    cases = [  # (row of the doc's table, start, walls, u0, constraint, rigid)
        ("balls blocked (rigid skeleton), walls held, u0 = 1 kPa by `setPressures`", REST, "held", 1e3, True, True),
        ("free balls as prepared (rattlers flying), constraint off, walls held, 1 kPa", PREPARED, "held", 1e3, False, False),
        ("the same with u0 = 0", PREPARED, "held", 0.0, False, False),
        ("the same, constraint on", PREPARED, "held", 1e3, True, False),
        ("balls at rest, constraint off, walls held, u0 = 10 kPa", REST, "held", 1e4, False, False),
        ("balls at rest, constraint on, walls held, u0 = 1 kPa", REST, "held", 1e3, True, False),
        ("balls at rest, constraint on, u0 = 10 kPa by `setPressures` alone; walls held", REST, "held", 1e4, True, False),
        ("balls at rest, constraint on, u0 = 10 kPa by `setPressures` alone; oedometric", REST, "oedometric", 1e4, True, False),
        ("balls at rest, constraint on, u0 = 10 kPa by `setPressures` alone; all walls stress-controlled", REST, "stress",
         1e4, True, False),
    ]
    rigid_half = None
    for row, start, how, u0, constraint, rigid in cases:
        t = time.time()
        half, lo, hi, gap = consolidate(spec, start, how, u0, constraint, rigid)
        rigid_half = half if rigid else rigid_half
        if u0:
            print(f"| {row} | {half:.3f}" if half else f"| {row} | never halves", end="")
            print(f"; the mean from {lo:+.2f} to {hi:+.2f} u0, at most {gap:.0f} Pa from Terzaghi's curve |"
                  f" ({time.time() - t:.0f} s)", flush=True)
        else:
            print(f"| {row} | the mean from {lo:+.0f} to {hi:+.0f} Pa | ({time.time() - t:.0f} s)", flush=True)
    t = time.time()
    modulus, cv, half, samples = terzaghi_step(spec)
    print(f"Terzaghi step: constrained modulus M {modulus:.3g} Pa (Ew/M = {EW / modulus:.4f}, M/Ew = {modulus / EW:.0f}); "
          f"c_v {cv:.4g} m2/s (c_v/c = {cv / C:.4f})")
    print(f"| **the test**: Terzaghi's step, balls at rest, constraint on, u0 = 10 kPa | **{half:.3f} x 0.197 H^2/c_v** |"
          f" (= {half * C / cv:.3f} x 0.197 H^2/c, {half * C / cv / rigid_half:.3f} x the rigid skeleton's t50; "
          f"{time.time() - t:.0f} s)")
    print("mean u/u0 (Terzaghi): " + ", ".join(f"T_v {T:.3f}: {u:.3f} ({terzaghi_mean(T):.3f})" for T, u in samples.values()),
          flush=True)


# -- 3. rattlers and the fluid: a growing noise -------------------------------------------------------------------
NOISE_STEPS, SAMPLE = 30000, 2000


def isotropic_step(spec, fluid_kw=None, held=False, dsig=2000.0):
    """A dsig isotropic step on the stress-controlled walls from rest, closed (no drained wall), sampled every
    SAMPLE steps: box strain, mean pressure, std of the spheres' pressures, rattlers moving > 1 mm/s."""
    O.loadTmp(REST)
    cell = spec.cell
    free = rattlers(spec)
    if held:
        hold(free)
    tsc = cell.controller()
    fluid = add_engine(**fluid_kw) if fluid_kw is not None else None
    O.run(1, True)
    v0 = cell.volume()
    tsc.goal1 = tsc.goal2 = tsc.goal3 = tsc.goal1 - dsig
    samples = []
    for k in range(NOISE_STEPS // SAMPLE):
        O.run(SAMPLE, True)
        strain = (v0 - cell.volume()) / v0
        if fluid:
            p = fluid.pressures()[spec.ball_ids]
            samples.append(((k + 1) * SAMPLE, strain, p.mean(), p.std(), int((speeds(free) > 1e-3).sum())))
        else:
            samples.append(((k + 1) * SAMPLE, strain, 0.0, 0.0, 0))
    return samples, len(free), fluid.chosenEvery if fluid else None


def part_noise(spec, dsig=2000.0):
    O.loadTmp(REST)
    n = 1 - ball_volume(spec) / spec.cell.volume()
    t = time.time()
    drained, nr, _ = isotropic_step(spec)
    k_free = dsig / drained[-1][1]
    drained_held, _, _ = isotropic_step(spec, held=True)
    k_held = dsig / drained_held[-1][1]
    print(f"noise: n {n:.3f}, {nr} rattlers; drained step (30,000 steps): K {k_free:.3g} Pa with free rattlers, "
          f"{k_held:.3g} Pa with them held ({time.time() - t:.0f} s)", flush=True)
    cases = [  # (row, engine, rattlers held)
        ("porosity law, every auto", dict(mode="coupled", pressureLaw="porosity"), False),
        ("porosity law, every 1", dict(mode="coupled", pressureLaw="porosity", every=1), False),
        ("porosity law, every 5", dict(mode="coupled", pressureLaw="porosity", every=5), False),
        ("paper law, every auto", dict(mode="coupled"), False),
        ("porosity law, every auto, rattlers held", dict(mode="coupled", pressureLaw="porosity"), True),
        ("porosity law, no constraint, coupled, every 5",
         dict(mode="coupled", pressureLaw="porosity", every=5, cellVolumeConstraint=False), False),
        ("porosity law, no constraint, undrained",
         dict(mode="undrained", pressureLaw="porosity", cellVolumeConstraint=False), False),
    ]
    late = NOISE_STEPS // 2
    for row, kw, held in cases:
        t = time.time()
        samples, _, every = isotropic_step(spec, kw, held)
        porosity = kw.get("pressureLaw") == "porosity"

        def b_over(k):
            return 1 / (1 + (n if porosity else 1.0) * k / EW)

        ks = [("K with free rattlers", k_free)] + ([("K with them held", k_held)] if held else [])
        b = "; ".join(kname + ": " + ", ".join(f"{s[2] / dsig / b_over(k):.2f} ({s[0]:,})" for s in samples
                                               if s[0] in (4000, 20000, NOISE_STEPS)) for kname, k in ks)
        std = [s[3] for s in samples if s[0] > late]
        moving = [s[4] for s in samples if s[0] > late]
        print(f"| {row} ({every}) | {samples[0][3]:.0f} Pa at {SAMPLE:,} steps, {min(std):.0f}-{max(std):.0f} Pa after {late:,} | "
              f"{samples[0][4]}, then {min(moving)}-{max(moving)} | {b} | ({time.time() - t:.0f} s)")
        print("    steps: box strain, u [Pa], std [Pa], rattlers > 1 mm/s: "
              + "; ".join(f"{s[0]}: {s[1]:.3g}, {s[2]:.1f}, {s[3]:.0f}, {s[4]}" for s in samples), flush=True)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--only", default=",".join(PARTS), help="comma-separated parts: " + ", ".join(PARTS))
    args = parser.parse_args(argv)
    parts = args.only.split(",")
    for p in parts:
        if p not in PARTS:
            parser.error(f"unknown part {p!r}")
    repo = os.path.dirname(os.path.dirname(os.path.abspath((lambda: None).__code__.co_filename)))
    print(provenance.header(repo, ["OMP_NUM_THREADS=" + os.environ.get("OMP_NUM_THREADS", "(unset)"), "yade", "-n", "-x",
                                   "scripts/box500_checks.py"] + list(argv)), flush=True)
    t = time.time()
    spec = build_box()
    print(f"box prepared in {time.time() - t:.0f} s", flush=True)
    for p in PARTS:
        if p in parts:
            globals()["part_" + p](spec)
    print(f"total {time.time() - t:.0f} s", flush=True)


main(sys.argv[1:])
sys.exit(0)
