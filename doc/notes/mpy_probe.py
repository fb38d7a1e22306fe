# Tiny probe of yade.mpy behaviour (3 processes: master + 2 workers, ~100 spheres, ~6 steps).
# Run: cd /tmp/mpytest && timeout -s KILL 150 yade-double -n -x mpyprobe.py
import sys
import numpy as np
from yade import mpy as mp

NP = 3
R = 0.5
HALO = 2 * R + R  # measurement sphere 2R around own ball + foreign radius


def say(*a):
    print("[rank %s]" % mp.rank, *a, flush=True)


class Probe(PyRunner):  # a Python subclass of PyRunner with Python-only state

    def __init__(self, **kw):
        PyRunner.__init__(self, command="probeRun()", iterPeriod=1, initRun=True, **kw)
        self.__dict__["pyState"] = "set-on-rank-%s" % mp.rank


O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()], label="collider"),
        InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                        [Law2_ScGeom_FrictPhys_CundallStrack()]),
        Probe(label="probe"),
        NewtonIntegrator(gravity=(0, -10, 0), damping=0.4, label="newton"),
        PyRunner(command="afterRun()", iterPeriod=1, initRun=True, label="after"),
]
PROBE = [e for e in O.engines if e.label == "probe"][0]

# two blocks of 4x3x4 touching spheres, block k -> subdomain k+1; a floor box owned by master (subdomain 0)
for sd in (1, 2):
    for i in range(4):
        for j in range(3):
            for k in range(4):
                bid = O.bodies.append(sphere(((sd - 1) * 4 + i + 0.5, j + 0.5, k + 0.5), R))
                O.bodies[bid].subdomain = sd
WALL = O.bodies.append(box(center=(4, -0.05, 2), extents=(6, 0.05, 3), fixed=True))
O.bodies[WALL].state.vel = (0, 0.5, 0)  # master-owned wall moving slowly (imposed velocity)
collider.verletDist = 0.1 * R
O.dt = 0.3 * PWaveTimeStep()
if mp.rank == 0:
    O.tags["probe:state"] = "written-by-master-before-mpirun"

calls = {"n": 0}


def probeRun():
    calls["n"] += 1
    s = mp.comm.allreduce(mp.rank, op=mp.MPI.SUM) if getattr(O, "splitted", False) else None
    if calls["n"] == 2 or (getattr(O, "splitted", False) and calls.get("listed") is None):
        calls["listed"] = True
        eng = [e for e in O.engines if e.label == "probe"][0]
        say("iter", O.iter, "splitted", getattr(O, "splitted", None), "engines:", [(type(e).__name__, e.label) for e in O.engines])
        say("probe in O.engines: type", type(eng).__name__, "| is script object:", eng is PROBE, "| pyState:",
            eng.__dict__.get("pyState", "<absent>"), "| command:", eng.command)
        say("O.tags probe:state ->", O.tags["probe:state"] if "probe:state" in O.tags.keys() else "<absent>")
        say("bodies present:", len([b for b in O.bodies]), "spheres owned:",
            len([b for b in O.bodies if b.subdomain == mp.rank and isinstance(b.shape, Sphere)]), "wall present:", O.bodies[WALL] is not None)
    if getattr(O, "splitted", False) and mp.rank > 0 and O.bodies[WALL] is not None:
        O.forces.addF(WALL, (0, 1000.0 * mp.rank, 0))  # one-step force on the master's wall
        if calls.get("perm") is None:
            O.forces.setPermF(WALL, (0, 0, 100.0 * mp.rank))  # permanent force on the master's wall
            calls["perm"] = True
    if s is not None and s != sum(range(mp.numThreads)):
        say("allreduce mismatch", s)


def afterRun():
    if not getattr(O, "splitted", False):
        return
    f = tuple(O.forces.f(WALL)) if O.bodies[WALL] is not None else None
    fs = mp.comm.gather(f, root=0)
    if mp.rank == 0:
        w = [np.array(x) for x in fs[1:] if x is not None]
        say("iter", O.iter, "master f(wall)=", np.round(np.array(f), 3), "sum of workers' local f(wall)=", np.round(sum(w), 3))


def haloCheck(tag):
    own = {b.id: np.array(b.state.pos) for b in O.bodies if b.subdomain == mp.rank and isinstance(b.shape, Sphere)}
    allOwned = {}
    for d in mp.comm.allgather(own):
        allOwned.update(d)
    wallPos = mp.comm.allgather(tuple(O.bodies[WALL].state.pos) if O.bodies[WALL] is not None else None)
    if mp.rank == 0:
        say(tag, "wall pos on master", wallPos[0], "| on workers", wallPos[1:])
        return
    present = {b.id for b in O.bodies if b.subdomain != mp.rank and isinstance(b.shape, Sphere)}
    ids = np.array(sorted(allOwned))
    X = np.array([allOwned[i] for i in ids])
    ownIds = np.array(sorted(own))
    Xo = X[np.searchsorted(ids, ownIds)]
    D = np.linalg.norm(Xo[:, None, :] - X[None, :, :], axis=2).min(axis=0)  # distance to nearest own ball
    foreign = ~np.isin(ids, ownIds)
    res = {}
    for lim in (2 * R + 1e-9, 2.5 * R, HALO, 4 * R):
        need = set(ids[foreign & (D <= lim)].tolist())
        res[round(lim, 3)] = (len(need), len(need - present))
    stale = max([np.linalg.norm(np.array(O.bodies[i].state.pos) - allOwned[i]) for i in present] + [0.0])
    sdb = O.bodies[O.subD.subdomains[mp.rank - 1]].shape
    say(tag, "foreign present", len(present), "| (needed, missing) by centre distance to nearest own ball:", res,
        "| max stale pos of halo:", stale, "| mirrorIntersections sizes:", [len(l) for l in O.subD.mirrorIntersections],
        "| intersections[rank]:", O.subD.intersections[mp.rank], "| own box:", tuple(sdb.boundsMin), tuple(sdb.boundsMax))


mp.mpirun(3, NP, withMerge=False)
haloCheck("phaseA(default)")

# phase B: master sends wall states; own subdomain box inflated before the Allgather in parallelCollide
MARGIN = 2 * R
_orig = mp.updateDomainBounds


def inflatedUpdateDomainBounds(subdomains):
    if mp.rank > 0:
        sd = O.bodies[subdomains[mp.rank - 1]].shape
        sd.boundsMin = sd.boundsMin - Vector3(MARGIN, MARGIN, MARGIN)
        sd.boundsMax = sd.boundsMax + Vector3(MARGIN, MARGIN, MARGIN)
    _orig(subdomains)


mp.updateDomainBounds = inflatedUpdateDomainBounds
mp.MASTER_UPDATE_STATES = True
mp.parallelCollide()  # collective, called by every rank outside the loop
haloCheck("phaseB(after inflated parallelCollide)")
mp.mpirun(3, NP, withMerge=False)
haloCheck("phaseB(after 3 more steps)")
if mp.rank == 0:
    say("done")
