#!/usr/bin/env bash
# Every test: set up (idempotent), build, then ctest runs the C++ tests, the core's Python tests under
# Debian's python3 and the YADE tests inside yade (one entry per file), as many at once as there are cores.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/tools/setup.sh"
cd "$here/build"
ctest --output-on-failure -j"$(nproc)" "$@"
