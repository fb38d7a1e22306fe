#!/usr/bin/env bash
# The main job: set up (idempotent), then prepare the paper's loose and dense specimens in both cells.
# (The undrained triaxial runs with plots join here as scripts/triaxial_loose.py and triaxial_dense.py land.)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/tools/setup.sh"
out="${1:-$here/results/specimens}"
mkdir -p "$out"
cd "$out"
yade -n -x "$here/scripts/make_specimens.py" --out "$out"
