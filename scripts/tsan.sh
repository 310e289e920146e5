#!/usr/bin/env bash
# The tests of the thread team and of the threaded grid stepping (network.threads,
# docs/simulator.md "Networks") under ThreadSanitizer: builds the two test binaries that hold
# them with clang in build-tsan/ and runs those tests; any data race fails.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
generator=()
command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
if [ ! -f build-tsan/build.ninja ] && [ ! -f build-tsan/Makefile ]; then
  rm -f build-tsan/CMakeCache.txt
  cmake -S . -B build-tsan "${generator[@]}" -DCMAKE_CXX_COMPILER=clang++ \
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g1" \
    -DSACRWB_SANITIZE=thread -DSACRWB_BUILD_BENCH=OFF
fi
cmake --build build-tsan --target test_core test_control --parallel "${SACRWB_JOBS:-2}"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1"
build-tsan/tests/test_core --gtest_filter='ThreadTeam.*'
build-tsan/tests/test_control --gtest_filter='Network.Threads*'
