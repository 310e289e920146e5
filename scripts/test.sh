#!/usr/bin/env bash
# Sets up the machine, builds, and runs the whole test suite (the README's second command).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure --parallel "${SACRWB_JOBS:-2}" "$@"
