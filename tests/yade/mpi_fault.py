"""scripts/mpi_box.py with a fault put into one worker (tests/yade/test_mpi.py): setting its balls' pore forces fails
on rank 2. Run it by mpiexec, so that every rank runs this file (mp.mpirun's own spawn would start the workers on
mpi_box.py, the script that calls it, without the fault)."""
import os
import sys

from msflow import scene_bodies

_set = scene_bodies.PermanentForces.set


def failing(self, forces):
    mp = sys.modules.get("yade.mpy")
    if mp is not None and getattr(mp, "rank", 0) == 2 and self.ids:
        raise RuntimeError("a fault put in by the test")
    return _set(self, forces)


scene_bodies.PermanentForces.set = failing
script = os.path.join(os.path.dirname(os.path.abspath(sys.argv[0])), "..", "..", "scripts", "mpi_box.py")  # (yade -x: argv[0] is this file)
sys.argv = [script] + sys.argv[1:]
exec(compile(open(script).read(), script, "exec"), globals())  # (in YADE's globals, as yade -x runs a script)
