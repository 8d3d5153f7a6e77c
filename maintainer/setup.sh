#!/usr/bin/env bash
# Installs cortexflow's dependencies from Debian's packages (when any is missing), configures
# and builds in build/. A second run is incremental: no apt call when everything is installed,
# and make rebuilds only what changed.
#
#   bash maintainer/setup.sh            # release build in build/
#   CI=true bash maintainer/setup.sh    # same, with warnings as errors
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

packages=(
  cmake make g++ pkg-config clang-format clang-tidy
  libeigen3-dev libfftw3-dev libopenmpi-dev openmpi-bin libhdf5-openmpi-dev
  libboost-dev libboost-math-dev pybind11-dev librandom123-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-dev python3-numpy python3-scipy python3-h5py-mpi python3-matplotlib
  python3-pytest python3-hypothesis python3-tqdm python3-sphinx python3-myst-parser python3-meshio python3-vtk9
)
missing=()
for package in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: missing packages need root (apt-get); run as root or install them" >&2
    exit 1
  fi
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

werror=OFF
if [ "${CI:-}" = "true" ] || [ "${CORTEXFLOW_WERROR:-}" = "ON" ]; then
  werror=ON
fi
if [ ! -f build/CMakeCache.txt ] || ! grep -q "CORTEXFLOW_WERROR:BOOL=${werror}" build/CMakeCache.txt; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCORTEXFLOW_WERROR="${werror}"
fi
cmake --build build -j "$(nproc)"
echo "setup: build ready in build/ (build/pycortexflow, build/cortexflow)"
