"""The file name of a benchmark box (a pure function, without YADE: scripts/benchmark_scale.py runs under plain
python3 and keeps the boxes that scripts/benchmark_engine.py builds under the same names)."""


def boxName(balls, fuzz=0.0, consolidate=400000, start="cloud", seed=1, friction=0.6):
    """``benchmark-box-<balls>[-fuzz<f>][-steps<n>][-<start>][-seed<s>][-friction<mu>].yade.gz``: each part
    that differs from the default is named, so boxes built differently never share a file."""
    return (f"benchmark-box-{balls}{f'-fuzz{fuzz:g}' if fuzz else ''}"
            f"{f'-steps{consolidate}' if consolidate != 400000 else ''}"
            f"{'' if start == 'cloud' else '-' + start}"
            f"{f'-seed{seed}' if seed != 1 else ''}"
            f"{f'-friction{friction:g}' if friction != 0.6 else ''}.yade.gz")
