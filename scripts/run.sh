#!/usr/bin/env bash
# Sets up the machine, builds, and runs the main job (the README's first command): the paper's
# baselines (FCFS, human drivers, uncontrolled IDM, a fixed-time signal, reservation-based AIM)
# on medium demand, side by side.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
./build/src/sacrwb simulate --controller fcfs,human,idm,signal,aim --demand medium --seed 1 --steps 1000
