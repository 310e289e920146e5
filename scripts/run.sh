#!/usr/bin/env bash
# Sets up the machine, builds, and runs the main job (the README's first command): the paper's
# FCFS baseline, human drivers and uncontrolled IDM traffic on medium demand, side by side.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
./build/src/sacrwb simulate --controller fcfs,human,idm --demand medium --seed 1 --steps 1000
