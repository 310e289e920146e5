#!/usr/bin/env bash
# Sets up the machine, builds, and runs the whole test suite (the README's second command);
# then, given no arguments, the unit tests again under AddressSanitizer + UndefinedBehavior-
# Sanitizer with every fuzzer's short run (scripts/sanitize.sh -LE slow, docs/checkpoints.md),
# and the threaded grid's tests under ThreadSanitizer (scripts/tsan.sh).
# Arguments go to ctest and skip the sanitizer pass; SACRWB_SANITIZE=0 skips it too.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
# A test that hangs fails after 10 minutes with its name and output (the longest takes ~45 s).
ctest --test-dir build --output-on-failure --timeout 600 --parallel "${SACRWB_JOBS:-2}" "$@"
if [ "$#" -eq 0 ] && [ "${SACRWB_SANITIZE:-1}" != 0 ]; then
  # Left to the release pass above (each 25-60 s under AddressSanitizer): the threaded grid's
  # bit-for-bit test, which runs under ThreadSanitizer below, the sanitizer that checks what it
  # is about; the lookahead manager's per-seed determinism and the approach blend's long
  # mixed-traffic episodes, whose code the shorter Lookahead.* tests run under the sanitizers;
  # and the README's commands, parsed by the same binary.
  bash scripts/sanitize.sh -LE slow -E "^(Network[.]ThreadsStepTheSameTrajectoriesBitForBit|\
Lookahead[.]IsDeterministicPerSeed|ApproachBlend[.]NoControlledVehicleCollidesInMixedTraffic|\
ReadmeCheck[.]EveryDocumentedCommandParses)$"
  bash scripts/tsan.sh
fi
