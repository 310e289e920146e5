#!/usr/bin/env bash
# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer, and every libFuzzer
# harness of fuzz/ for a short fixed number of inputs (docs/checkpoints.md). Builds with clang
# in build-san/ (every target also carries the fuzzers' coverage instrumentation, so one build
# serves both). Any sanitizer report fails its test. Arguments go to ctest (e.g. -L fuzz).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/clang_configure.sh build-san -DSACRWB_SANITIZE=address,undefined -DSACRWB_FUZZ=ON
cmake --build build-san --parallel "${SACRWB_JOBS:-2}"
# LibTorch is not instrumented: its one-time allocations at exit are not our leaks.
export ASAN_OPTIONS="detect_leaks=0:strict_string_checks=1:detect_stack_use_after_return=1"
# Nor are the thread pools of OpenMP and OpenBLAS, whose workers the sanitizer cannot check:
# one thread each, fewer threads to stall (a call that asks for more still gets them). CI once
# hung in this pass on one test for its whole limit; the output it kept did not name the test.
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# A test that hangs fails after 10 minutes with its name and output, as in scripts/test.sh.
ctest --test-dir build-san --output-on-failure --timeout 600 --parallel "${SACRWB_JOBS:-2}" "$@"
