"""scripts/benchmark_scale.py --quick as a smoke test: it runs YADE at two sizes and writes its table, JSON and
figure. The timing targets live in the benchmark's document (doc/scaling.md), not here."""
import json
import os
import shutil
import subprocess

import pytest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "benchmark_scale.py")


@pytest.mark.skipif(shutil.which("yade") is None, reason="needs YADE")
def test_quick_mode_writes_every_size_and_run(tmp_path):
    doc, fig, js = tmp_path / "scaling.md", tmp_path / "fig" / "scaling.png", tmp_path / "b.json"
    done = subprocess.run(["/usr/bin/python3", SCRIPT, "--quick", "--boxes", str(tmp_path), "--json", str(js),
                           "--doc", str(doc), "--figure", str(fig)], capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    results = json.loads(js.read_text())["results"]
    assert [r["balls"] for r in results] == [300, 600]
    for r in results:
        assert {run["run"] for run in r["runs"]} == {"coupled, every 1", "coupled, every 5", "coupled, every 20",
                                                     "undrained", "auto", "FlowEngine (DEM-PFV)"}
        assert all(run["ratio"] > 0 for run in r["runs"]) and r["engineBytesPerBall"] is not None
    text = doc.read_text()
    assert "| coupled, every 1: ratio to dry |" in text and "| FlowEngine (DEM-PFV): ratio to dry |" in text and "300 balls" in text and "600 balls" in text
    assert fig.stat().st_size > 10000
