"""Smoke test of scripts/benchmark_membership.py at a small size: it runs, writes its JSON and page, and the
scenarios did what they say (counts only: timings are the benchmark's business, not a test's)."""
import json
import math
import os
import subprocess
import sys

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "benchmark_membership.py")


def test_small_run_writes_every_scenario_and_the_far_ball_rebuilds_nothing_but_itself(tmp_path):
    out, doc = tmp_path / "m.json", tmp_path / "m.md"
    done = subprocess.run([sys.executable, SCRIPT, "--sizes", "400", "--rounds", "6", "--json", str(out), "--doc", str(doc)],
                          capture_output=True, text=True, timeout=300, env=dict(os.environ, OMP_NUM_THREADS="1"))
    assert done.returncode == 0, done.stderr[-2000:]
    res = json.loads(out.read_text())["sizes"]["400"]
    assert all(math.isfinite(r["us_per_ball"]) and r["us_per_ball"] > 0 for r in res.values())
    assert res["creep"]["full_per_100"] == 0 and res["creep"]["local_per_100"] == 0
    assert res["far ball"]["full_per_100"] == 0 and res["far ball"]["local_per_100"] == 100
    assert res["one fast"]["full_per_100"] == 0
    assert res["all drift"]["full_per_100"] > 0
    page = doc.read_text()
    assert "Generated on commit" in page and "| 400 | far ball |" in page
