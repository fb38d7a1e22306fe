#!/usr/bin/env bash
# The main job: set up (idempotent), then the paper's undrained triaxial tests on the loose and dense
# specimens (cylindrical cell, full measurement-sphere method), with their figures, and both on one set of
# axes. Results in results/loose, results/dense and results/ (or the directory given as $1).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/tools/setup.sh"
out="${1:-$here/results}"
mkdir -p "$out"
cd "$out"
yade -n -x "$here/scripts/triaxial_loose.py" --out "$out/loose"
yade -n -x "$here/scripts/triaxial_dense.py" --out "$out/dense"
/usr/bin/python3 "$here/scripts/plot_loose_dense.py" --loose "$out/loose" --dense "$out/dense" --out "$out"
