#!/usr/bin/env bash
# Configures DIR (once) as a clang Release build at -O1 -g1 without the benchmarks, the base of
# the sanitizer builds (scripts/sanitize.sh, scripts/tsan.sh); the other arguments are CMake
# options (the sanitizers). A configure that failed leaves a cache but no build files: it
# starts afresh.
# Usage: scripts/clang_configure.sh DIR [CMAKE_OPTION...]
set -euo pipefail
cd "$(dirname "$0")/.."
dir="$1"
shift
generator=()
command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
if [ ! -f "$dir/build.ninja" ] && [ ! -f "$dir/Makefile" ]; then
  rm -f "$dir/CMakeCache.txt"
  cmake -S . -B "$dir" "${generator[@]}" -DCMAKE_CXX_COMPILER=clang++ \
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g1" -DSACRWB_BUILD_BENCH=OFF "$@"
fi
