#!/usr/bin/env bash
# Configures and builds sacrwb in build/ (Release, Ninja when present, ccache when present),
# with compiler warnings as errors: the tree builds warning-free, and CI keeps it so.
# Arguments are CMake options (e.g. -DSACRWB_SANITIZE=address); given, they reconfigure an
# existing build/ too.
set -euo pipefail
cd "$(dirname "$0")/.."
generator=()
command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
# A configure that failed (say, before setup.sh installed LibTorch) leaves a cache but no build
# files, and the cache would keep what it did not find then (libsumo): start it afresh.
if [ -f build/CMakeCache.txt ] && [ ! -f build/build.ninja ] && [ ! -f build/Makefile ]; then
  rm -f build/CMakeCache.txt
fi
if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DSACRWB_WERROR=ON "$@"
elif [ "$#" -gt 0 ] || ! grep -q '^SACRWB_WERROR:BOOL=ON' build/CMakeCache.txt; then
  cmake -S . -B build -DSACRWB_WERROR=ON "$@"
fi
cmake --build build --parallel "${SACRWB_JOBS:-2}"
