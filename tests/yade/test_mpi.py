"""The engine under YADE's MPI layer (yade.mpy): the master's fluid update on the workers' balls is the serial
engine's, to the bit, with 2 and 4 workers, spawned by mp.mpirun or started by mpiexec; each worker holds its own
balls' pore forces; walls the master moves move on the workers; two runs at YADE's prompt follow each other; an
error reaches every rank instead of leaving the others waiting. The workers' own update (mpiFluid='workers') is
the master's to round-off, and refuses a halo too thin for the measurement spheres.

Each case runs scripts/mpi_box.py in new processes on the paper's loose box specimen (185 balls, its walls
held still, gravity on). Both runs go K steps in one process first (every rank alike), then one step split (or
not): that step's update sees the same positions in both, so its pressures and forces must agree exactly. Later
steps cannot: mpy's split makes the ball-wall contacts again (their shear forces restart from zero), so the DEM
itself departs from the serial run (4e-9 m in the first step here, the same without the engine; doc/user-guide.md).
"""
import json
import os
import shutil
import signal
import subprocess

import numpy as np
import pytest
from yade import O

from msflow import specimen

HERE = os.path.dirname(os.path.abspath(__file__))
SPLIT_RUN = os.path.join(HERE, "..", "..", "scripts", "mpi_box.py")
SHEAR = os.path.join(HERE, "..", "..", "scripts", "triaxial_mpi.py")
PRERUN = "20"

pytestmark = pytest.mark.skipif(shutil.which("mpiexec") is None, reason="no MPI launcher")
MPIEXEC = ("mpiexec", "--allow-run-as-root", "--oversubscribe")


@pytest.fixture(scope="module", autouse=True)
def mpi_starts():
    """Skip the module, with Open MPI's own words, where two ranks cannot start and meet (a container without a
    usable network interface, a launcher without slots): that is the machine's limit, not the engine's fault."""
    cmd = list(MPIEXEC) + ["-n", "2", "/usr/bin/python3", "-c", "from mpi4py import MPI; MPI.COMM_WORLD.barrier()"]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired:
        pytest.skip("MPI cannot start here: two ranks of mpi4py did not meet within 120 s")
    if done.returncode != 0:
        pytest.skip(f"MPI cannot start here: {(done.stdout + done.stderr).strip()[-500:]}")


@pytest.fixture(scope="module")
def scene_file(tmp_path_factory):
    specimen.prepare("box", "loose", seed=1)  # (mpi_box.py takes its controller out and holds its walls)
    path = str(tmp_path_factory.mktemp("mpi") / "box.yade.bz2")
    O.save(path)
    return path


def launch(cmd, timeout=240, prompt=None):
    """Run *cmd* in a new session; returns (its exit code, its output). With *prompt*, those lines are typed into
    its standard input."""
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True,
                            stdin=subprocess.PIPE if prompt is not None else subprocess.DEVNULL,
                            env=dict(os.environ, OMP_NUM_THREADS="1"))
    try:
        text, _ = proc.communicate(input=prompt, timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        text, _ = proc.communicate()
        pytest.fail(f"{' '.join(cmd)} hung for {timeout} s:\n{text[-3000:]}")
    return proc.returncode, text


def run(scene, out, *args, launcher=(), timeout=240, prompt=None, script=SPLIT_RUN):
    """One run of mpi_box.py; returns (its exit code, its output, the master's record or None). With *prompt*
    (lines to type), YADE's prompt is left open (no -x) and they are typed into it."""
    cmd = list(launcher) + ["yade"] + (["-n", "-x"] if prompt is None else []) + [script, scene, out] + list(args)
    code, text = launch(cmd, timeout, prompt)
    record = json.load(open(out)) if os.path.exists(out) else None
    return code, text, record


@pytest.fixture(scope="module")
def serial(scene_file, tmp_path_factory):
    out = str(tmp_path_factory.mktemp("serial") / "serial.json")
    code, text, record = run(scene_file, out, "--serial", "--prerun", PRERUN, "--steps", "1")
    assert code == 0 and record is not None, text[-3000:]
    return record


def assert_same_update(serial, split):
    assert split["ids"] == serial["ids"] and split["updates"] == serial["updates"] == int(PRERUN) + 1
    p0, p1 = np.array(serial["pressures"]), np.array(split["pressures"])
    assert np.abs(p0).max() > 100.0  # (gravity has loaded the fluid: a comparison of zeros would prove nothing)
    scale = np.abs(p0).max()
    assert np.abs(p1 - p0).max() <= 1e-10 * scale
    for name in ("ballForces", "wallForces"):
        f0, f1 = np.array(serial[name]), np.array(split[name])
        assert f0.shape == f1.shape and np.abs(f0).max() > 0
        assert np.abs(f1 - f0).max() <= 1e-10 * np.abs(f0).max()
    held = np.array([split["held"][str(i)] for i in split["ids"]])  # what each worker holds on its own balls
    assert np.array_equal(held, np.array(split["ballForces"]))


@pytest.mark.parametrize("nproc", [3, 5])
def test_the_split_update_is_the_serial_one_with_two_and_four_workers(scene_file, serial, tmp_path, nproc):
    code, text, split = run(scene_file, str(tmp_path / "split.json"), "--np", str(nproc), "--prerun", PRERUN, "--steps", "1")
    assert code == 0 and split is not None, text[-3000:]
    assert_same_update(serial, split)


def test_the_same_under_mpiexec(scene_file, serial, tmp_path):
    code, text, split = run(scene_file, str(tmp_path / "split.json"), "--np", "3", "--prerun", PRERUN, "--steps", "1",
                            launcher=MPIEXEC + ("-n", "3"))
    assert code == 0 and split is not None, text[-3000:]
    assert_same_update(serial, split)


def test_walls_the_master_moves_move_on_the_workers_too(scene_file, tmp_path):
    """An isotropic compression, the walls moving in at 0.01 m/s for 300 steps: the fluid sees the master's walls,
    the workers' contacts their copies, which mpy updates only with MASTER_UPDATE_STATES (the engine turns it on,
    with the barrier YADE 2023.02a misses: msflow.mpi_link.followWalls). With stale copies the largest pressure
    departs from the serial run's by 39 % and the wall forces by 14 %; with them, by 1 % and 0.4 %: what is left
    is mpy's own departure (its split makes the ball-wall contacts again), hence the bounds of 10 % and 3 %."""
    common = ("--steps", "300", "--compress", "0.01")
    code, text, serial = run(scene_file, str(tmp_path / "serial.json"), "--serial", *common)
    assert code == 0 and serial is not None, text[-3000:]
    code, text, split = run(scene_file, str(tmp_path / "split.json"), *common)
    assert code == 0 and split is not None, text[-3000:]
    p0, p1 = np.array(serial["pressures"]), np.array(split["pressures"])
    assert np.abs(p0).max() > 1000.0
    assert abs(p1.mean() - p0.mean()) <= 1e-3 * abs(p0.mean())  # (the cell's strain, the walls' alone)
    assert np.abs(p1 - p0).max() <= 0.10 * np.abs(p0).max()
    w0, w1 = np.array(serial["wallForces"]), np.array(split["wallForces"])
    assert np.abs(w1 - w0).max() <= 0.03 * np.abs(w0).max()


def test_at_yades_prompt_two_runs_one_after_the_other(scene_file, tmp_path):
    """Interactive: the workers wait in mpy's command loop between runs, and each mp.mpirun at the prompt sends
    them there; the engine goes on from where the last run left it."""
    typed = ("mp.mpirun(5, 3, False)\nprint('FIRST', flow.updates)\nmp.mpirun(5, 3, True)\n"
             "print('SECOND', flow.updates, math.isfinite(flow.meanPressure()))\nmp.disconnect()\nexit()\n")
    code, text, _ = run(scene_file, str(tmp_path / "unused.json"), "--interactive", prompt="import math\n" + typed)
    assert code == 0, text[-3000:]
    assert "FIRST 5" in text and "SECOND 10 True" in text, text[-3000:]


def test_auto_keeps_the_workers_on_its_schedule(scene_file, tmp_path):
    """auto changes the interval (and here picks the lumped model, which asks the workers for nothing but walls):
    the workers' copies of the PyRunner must follow, or the next update would wait for them for ever."""
    code, text, split = run(scene_file, str(tmp_path / "auto.json"), "--mode", "auto", "--every", "0", "--steps", "300")
    assert code == 0 and split is not None, text[-3000:]
    assert 1 < split["updates"] < 300


def test_a_worker_that_fails_stops_every_rank(scene_file, tmp_path):
    """A worker's own failure (here setting its balls' forces, which no reply follows) reaches the master at the
    update's end, and every rank stops with it."""
    code, text, split = run(scene_file, str(tmp_path / "bad.json"), "--np", "3", "--steps", "3", timeout=120,
                            script=os.path.join(HERE, "mpi_fault.py"),
                            launcher=MPIEXEC + ("-n", "3"))
    assert code != 0 and split is None
    assert "rank 2 could not answer 'forces'" in text and "a fault put in by the test" in text, text[-3000:]


def test_an_error_on_the_master_stops_every_rank(scene_file, tmp_path):
    code, text, split = run(scene_file, str(tmp_path / "bad.json"), "--steps", "3", "--reallocate", "1", timeout=120)
    assert code != 0 and split is None
    assert "REALLOCATE_FREQUENCY" in text


@pytest.mark.parametrize("nproc", [3, 5])
def test_the_workers_update_is_the_masters_with_two_and_four_workers(scene_file, tmp_path, nproc):
    """mpiFluid='check': after the master's first update the workers update their own spheres on their halos
    (msflow.mpi_fluid), and the master updates every ball beside them from the same positions. Over 30 updates
    their pressures, strains and ball forces agree to round-off (the cell's sums add in another order); a wall's
    force to its pressure's round-off over its area (the largest wall force here is a small part of the largest
    pressure times a wall's area, so it is the scale)."""
    code, text, run_ = run(scene_file, str(tmp_path / "check.json"), "--np", str(nproc), "--prerun", PRERUN,
                           "--steps", "30", "--mpi-fluid", "check")
    assert code == 0 and run_ is not None, text[-3000:]
    found = run_["mpiCheck"]
    assert set(found) == {"pressures", "strains", "ballForces", "wallForces", "wallPressures"}, found
    for name in ("pressures", "strains", "ballForces", "wallPressures"):
        assert found[name] <= 1e-10, (name, found)
    assert len(run_["halo"]) == nproc - 1 and all(own > 0 and halo > 0 and sent > 0 for own, halo, sent in run_["halo"])


def test_a_new_time_step_is_judged_by_the_master_and_handed_over_again(scene_file, tmp_path):
    """O.dt shortened at the 10th split step: that update is the master's, which judges it, and the workers take
    the next ones again, still the master's update to round-off."""
    code, text, run_ = run(scene_file, str(tmp_path / "dt.json"), "--np", "3", "--prerun", PRERUN, "--steps", "30",
                           "--mpi-fluid", "check", "--dt-change", "10")
    assert code == 0 and run_ is not None, text[-3000:]
    assert run_["updates"] == int(PRERUN) + 30
    for name in ("pressures", "strains", "ballForces", "wallPressures"):
        assert run_["mpiCheck"][name] <= 1e-10, (name, run_["mpiCheck"])
    assert run_["handovers"] == 2


def test_the_workers_and_the_master_follow_the_same_run(scene_file, tmp_path):
    """60 steps with the workers' update and with the master's: the same DEM (mpy's), the same fluid to round-off."""
    common = ("--np", "3", "--prerun", PRERUN, "--steps", "60")
    records = {}
    for mode in ("master", "workers"):
        code, text, records[mode] = run(scene_file, str(tmp_path / f"{mode}.json"), *common, "--mpi-fluid", mode)
        assert code == 0 and records[mode] is not None, text[-3000:]
    p0, p1 = (np.array(records[m]["pressures"]) for m in ("master", "workers"))
    assert records["master"]["updates"] == records["workers"]["updates"] == int(PRERUN) + 60
    assert np.abs(p0).max() > 100.0
    assert np.abs(p1 - p0).max() <= 1e-9 * np.abs(p0).max()
    w0, w1 = (np.array(records[m]["wallForces"]) for m in ("master", "workers"))
    assert np.abs(w1 - w0).max() <= 1e-8 * np.abs(w0).max()


def test_a_halo_too_thin_for_the_spheres_is_refused(scene_file, tmp_path):
    """mpy's own halo reaches a ball radius or two: without the engine's widening, the workers refuse to update."""
    code, text, run_ = run(scene_file, str(tmp_path / "thin.json"), "--np", "3", "--prerun", PRERUN, "--steps", "5",
                           "--mpi-fluid", "workers", "--thin-halo", timeout=120)
    assert code != 0 and run_ is None
    assert "the halo is too thin for the measurement spheres" in text, text[-3000:]


def test_a_collider_without_the_label_mpy_needs_is_refused(scene_file, tmp_path):
    """mpy finds the collider by its label 'collider': without it the split has no intersections (no wall, no
    halo on any worker), which the engine refuses on every rank instead of running on without contact forces."""
    code, text, run_ = run(scene_file, str(tmp_path / "unlabelled.json"), "--np", "3", "--steps", "3",
                           "--collider-label", "sweeper", timeout=120)
    assert code != 0 and run_ is None
    assert "must be labelled 'collider'" in text, text[-3000:]


def shear(scene, where, *args):
    """One run of triaxial_mpi.py (200 steps, a row every 20) into *where*; returns its run.json."""
    code, text = launch(["yade", "-n", "-x", SHEAR, scene, "--out", str(where), "--steps", "200", "--row", "20",
                         "--no-plots"] + list(args))
    assert code == 0 and os.path.exists(os.path.join(where, "run.json")), text[-3000:]
    return json.load(open(os.path.join(where, "run.json")))


@pytest.fixture(scope="module")
def serial_shears(scene_file, tmp_path_factory):
    """The serial shear as loaded, and the one that makes the contacts that the split of 2 workers makes again."""
    where = tmp_path_factory.mktemp("shear")
    return (shear(scene_file, where / "as-loaded", "--serial"),
            shear(scene_file, where / "reset", "--serial", "--reset-contacts", "--np", "3"))


def test_the_triaxial_shear_at_yades_prompt(scene_file, tmp_path):
    """triaxial_mpi.py --interactive: two runs typed at YADE's prompt follow each other, and write() saves them."""
    typed = ("mp.mpirun(40, 3, False)\nprint('FIRST', len(servo.rows))\nmp.mpirun(40, 3, True)\n"
             "print('SECOND', len(servo.rows), servo.rows[-1]['iter'] - servo.rows[0]['iter'])\nwrite(0, 3)\n"
             "mp.disconnect()\nexit()\n")
    code, text = launch(["yade", SHEAR, scene_file, "--out", str(tmp_path / "prompt"), "--row", "20", "--no-plots",
                         "--interactive"], prompt=typed)
    assert code == 0, text[-3000:]
    assert "FIRST 2" in text and "SECOND 4 60" in text, text[-3000:]
    assert len(json.load(open(tmp_path / "prompt" / "run.json"))["rows"]) == 4


@pytest.mark.parametrize("fluid", ["master", "workers"])
def test_the_triaxial_shear_split_is_the_serial_one(scene_file, serial_shears, tmp_path, fluid):
    """scripts/triaxial_mpi.py: the undrained shear of the box, its side walls held at sigma3 by msflow's servo
    after mpy's force sum (msflow.mpi_servo), split over 2 workers. It is the serial run that makes the split's
    contacts again (--reset-contacts) to round-off: the contact stiffness the workers sum equals the serial one,
    and over 200 steps the mean pore pressure and q agree within 1e-8 sigma3 and the balls' positions within
    1e-9 m, where the serial run's own sensitivity to a one-ulp move of every coordinate is 1e-12 sigma3 at 100
    steps (measured; the split adds its sums in another order, which is such a perturbation). The serial run as
    loaded departs from it by 6e-4 sigma3 (measured): the bound tells the two apart. A servo that read the walls
    before mpy's sum would see no contact force and move the walls at full speed."""
    loaded, reference = serial_shears
    split = shear(scene_file, tmp_path / "split", "--np", "3", "--mpi-fluid", fluid)
    s3 = reference["sigma3"]
    assert [r["iter"] for r in split["rows"]] == [r["iter"] for r in reference["rows"]] and len(split["rows"]) == 10
    k0, k1 = np.array(reference["firstStiffness"]), np.array(split["firstStiffness"])
    assert k0.min() > 0 and np.abs(k1 - k0).max() <= 1e-12 * k0.max()
    u0, u1, uLoaded = (np.array([r["u"] for r in rec["rows"]]) for rec in (reference, split, loaded))
    q0, q1 = (np.array([r["q"] for r in rec["rows"]]) for rec in (reference, split))
    assert u0[-1] > 50.0 and q0[-1] > 5e3  # (the shear has loaded the fluid and the skeleton)
    assert np.abs(u1 - u0).max() <= 1e-8 * s3 and np.abs(q1 - q0).max() <= 1e-8 * s3
    assert np.abs(np.array(split["positions"]) - np.array(reference["positions"])).max() <= 1e-9
    assert np.abs(uLoaded - u0).max() > 1e-5 * s3
    for r in split["rows"]:
        assert abs(r["sigmaX"] - s3) <= 0.02 * s3 and abs(r["sigmaZ"] - s3) <= 0.02 * s3, r
