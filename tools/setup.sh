#!/usr/bin/env bash
# One-command set-up on Debian 12: system packages (idempotent), build, install the Python module
# where Debian's /usr/bin/python3 (the interpreter YADE runs) finds it from any directory.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

packages=(
  yade                      # the DEM, and FlowEngine for the comparisons
  build-essential cmake
  libeigen3-dev             # small dense linear algebra in the core
  libboost-python-dev libboost-numpy-dev   # bindings, as YADE itself uses
  python3-dev python3-numpy python3-matplotlib python3-pytest
  libgtest-dev googletest
  openmpi-bin python3-mpi4py  # yade.mpy's launcher and communicator (yade depends on them; named for the MPI tests)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all Debian packages present"
fi

cmake -S "$here" -B "$here/build" -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3
cmake --build "$here/build" -j"$(nproc)"
cmake --install "$here/build"
/usr/bin/python3 -c "import msflow, sys; print('setup: msflow', msflow.__version__, 'from', msflow.__file__)"
