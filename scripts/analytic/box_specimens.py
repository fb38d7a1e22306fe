"""The paper's box specimens that the analytic cases share, prepared once into the suite's cache."""
import os

from msflow import comparison_runs


def box_specimen(state, seed, cache):
    """The path of the paper's box specimen (*state*, *seed*), prepared and saved under *cache* the first time."""
    path = os.path.join(cache, f"box-{state}-{seed}.yade.gz")
    if not os.path.exists(path):
        os.makedirs(cache, exist_ok=True)
        comparison_runs.prepare(state, seed, path)
    return path
