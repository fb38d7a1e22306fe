"""Run pytest inside YADE and exit with pytest's status.

    yade -n -x tests/yade/run_pytest.py tests/yade/test_specimen.py [pytest options]

``yade -x`` passes the remaining arguments to the script in ``sys.argv`` and exits with the
code given to ``sys.exit`` (checked on YADE 2023.02a).  msflow must be importable: installed by
``tools/setup.sh``, or the build tree's ``build/python`` on ``PYTHONPATH`` (as ctest sets it).
"""
import sys

import pytest

try:
    import msflow  # noqa: F401
except ImportError as err:
    print(f"run_pytest: msflow is not importable ({err}); run tools/setup.sh first", file=sys.stderr)
    sys.exit(2)

sys.exit(int(pytest.main(sys.argv[1:] + ['-p', 'no:cacheprovider'])))
