#!/usr/bin/env bash
# Golden outputs: a fixed set of `simulate`, `eval`, `compare` and `train` results, recorded by
# one build and compared against another, so a refactor can show that it changed nothing (or
# name what it changed). docs/architecture.md ("Checking a refactor") says how to use it.
#   bash scripts/golden.sh record DIR   write the set into DIR (made anew)
#   bash scripts/golden.sh check DIR    record the set afresh and compare it with DIR: exit 0 when
#                                       identical, 1 with one line per file that differs
# The binary is build/src/sacrwb, or $SACRWB_BIN. Wall-clock fields are dropped: what remains
# is a function of the code, the config and the seed.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
usage() {
  echo "usage: bash scripts/golden.sh record DIR | check DIR" >&2
  exit 2
}
[ "$#" -eq 2 ] || usage
mode=$1
target=$2
case "$mode" in record | check) ;; *) usage ;; esac
bin=${SACRWB_BIN:-$root/build/src/sacrwb}
[ -x "$bin" ] || { echo "golden: no binary at $bin (build first, or set SACRWB_BIN)" >&2; exit 2; }
python=/usr/bin/python3

# JSON with every key naming wall-clock time removed, keys sorted: one file a result.
strip_json() {
  "$python" -c '
import json, sys
def clean(x):
    if isinstance(x, dict):
        return {k: clean(v) for k, v in x.items() if "wall" not in k and k != "steps_per_s"}
    if isinstance(x, list):
        return [clean(v) for v in x]
    return x
print(json.dumps(clean(json.load(sys.stdin)), sort_keys=True, indent=1))'
}
# A CSV without its wall-clock columns.
strip_csv() {
  "$python" -c '
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
keep = [i for i, c in enumerate(rows[0]) if "wall" not in c and c != "steps_per_s"]
w = csv.writer(sys.stdout, lineterminator="\n")
for r in rows:
    w.writerow([r[i] for i in keep if i < len(r)])' "$1"
}

record() {
  local out=$1
  rm -rf "$out"
  mkdir -p "$out"
  local scratch
  scratch=$(mktemp -d)
  trap 'rm -rf "$scratch"' RETURN
  local n=0
  # Every rule controller on both layouts, every vehicle controlled and half of them human.
  for layout in dedicated shared; do
    for rv in 1 0.5; do
      for demand in medium high; do
        for c in idm human fcfs signal aim allway_stop; do
          "$bin" simulate --controller "$c" --layout "$layout" --demand "$demand" --seed 7 \
            --steps 300 --set "world.rv_rate=$rv" --format json |
            strip_json >"$out/simulate_${layout}_rv${rv}_${demand}_${c}.json"
          n=$((n + 1))
        done
      done
    done
  done
  # A 2 x 2 grid.
  for rv in 1 0.5; do
    for c in fcfs aim human; do
      "$bin" simulate --controller "$c" --demand high --seed 3 --steps 200 \
        --set network.rows=2 --set network.cols=2 --set "world.rv_rate=$rv" --format json |
        strip_json >"$out/simulate_grid2x2_rv${rv}_${c}.json"
      n=$((n + 1))
    done
  done
  # Every shipped model through eval's protocol, and the managers on the shared layout and a grid.
  for m in sac-rwb-medium wang-medium safe-sac safe-sac-grid red-team; do
    for rv in 1 0.5; do
      "$bin" eval --run "models/$m" --seeds 1 --episodes 1 --steps 300 --demand high \
        --set "world.rv_rate=$rv" --format json 2>/dev/null |
        strip_json >"$out/eval_${m}_rv${rv}.json"
      n=$((n + 1))
    done
  done
  "$bin" eval --run models/safe-sac --seeds 1 --episodes 1 --steps 300 --demand high \
    --set layout.layout=shared --set world.rv_rate=0.5 --format json 2>/dev/null |
    strip_json >"$out/eval_safe-sac_shared_rv0.5.json"
  "$bin" eval --run models/safe-sac-grid --seeds 1 --episodes 1 --steps 200 --demand high \
    --set network.rows=2 --set network.cols=2 --format json 2>/dev/null |
    strip_json >"$out/eval_safe-sac-grid_grid2x2.json"
  n=$((n + 2))
  # A small compare: its table, as report reads it.
  cat >"$scratch/compare.toml" <<'EOF'
[compare]
controllers = "fcfs,aim"
runs = "safe-sac=models/safe-sac"
demands = "medium"
seeds = 2
episodes = 1
steps = 200
min_crossed = 0
EOF
  (cd "$root" && "$bin" compare --config "$scratch/compare.toml" --out "$scratch/compare" \
    >/dev/null 2>&1)
  strip_csv "$scratch/compare/table.csv" >"$out/compare_table.csv"
  n=$((n + 1))
  # Three short trainings: SAC-RWB, the learned manager over its curriculum, Wang's DQN.
  local common=(--set train.episodes=3 --set episode.steps=80 --set train.checkpoint_every=3)
  "$bin" train --config configs/quick.toml --out "$scratch/sac" --seed 1 --quiet "${common[@]}" \
    --set sac.hidden=32 >/dev/null
  "$bin" train --config configs/safe-sac.toml --out "$scratch/manager" --seed 1 --quiet \
    "${common[@]}" --set sac.hidden=32 --set sac.warmup_steps=50 >/dev/null
  "$bin" train --config configs/wang-quick.toml --out "$scratch/wang" --seed 1 --quiet \
    "${common[@]}" --set dqn.hidden=32 --set dqn.warmup_steps=50 >/dev/null
  for r in sac manager wang; do
    strip_csv "$scratch/$r/metrics.csv" >"$out/train_${r}_metrics.csv"
    n=$((n + 1))
  done
  echo "golden: $n results in $out"
}

case "$mode" in
  record) record "$target" ;;
  check)
    [ -d "$target" ] || { echo "golden: no recorded set at $target" >&2; exit 2; }
    fresh=$(mktemp -d)
    record "$fresh/now" >/dev/null
    status=0
    for f in "$target"/* "$fresh/now"/*; do
      name=$(basename "$f")
      if [ ! -e "$target/$name" ]; then
        echo "golden: new: $name"
        status=1
      elif [ ! -e "$fresh/now/$name" ]; then
        echo "golden: missing: $name"
        status=1
      elif [ "$f" = "$target/$name" ] && ! cmp -s "$target/$name" "$fresh/now/$name"; then
        echo "golden: differs: $name ($(diff "$target/$name" "$fresh/now/$name" | grep -c '^>') lines)"
        status=1
      fi
    done
    [ "$status" -eq 0 ] && echo "golden: identical to $target ($(ls "$target" | wc -l) results)"
    rm -rf "$fresh"
    exit "$status"
    ;;
esac
