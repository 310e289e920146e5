#!/usr/bin/env bash
# The tests of the thread team and of the threaded grid stepping (network.threads,
# docs/simulator.md "Networks") under ThreadSanitizer: builds the two test binaries that hold
# them with clang in build-tsan/ and runs those tests; any data race fails.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/clang_configure.sh build-tsan -DSACRWB_SANITIZE=thread
cmake --build build-tsan --target test_core test_control --parallel "${SACRWB_JOBS:-2}"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1"
build-tsan/tests/test_core --gtest_filter='ThreadTeam.*'
build-tsan/tests/test_control --gtest_filter='Network.Threads*'
