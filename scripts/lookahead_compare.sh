#!/usr/bin/env bash
# The lookahead manager against every rule on the cells of docs/ordering.md: `eval`, seeds
# 1001-1003, >= 30,000 crossed per cell, the same protocol for every controller. Cells are kept
# in out/lookahead-cells and skipped when present (a stopped run resumes); LABELS="a b" re-runs
# only those controllers, SKIP="a b" leaves those out, CELLS="dedicated_1_high_1.5 ..." runs
# only those cells; --tables-only
# rewrites results/lookahead/table.md from its table.csv. Hours on two cores, most of them the
# lookahead manager's mixed-traffic cells.
set -euo pipefail
cd "$(dirname "$0")/.."
sacrwb=${SACRWB:-build/src/sacrwb}
dir=results/lookahead
mkdir -p "$dir"
cells=out/lookahead-cells
mkdir -p "$cells"

run_eval() {
  local label=$1 layout=$2 rv=$3 demand=$4 scale=$5 who=() flows=()
  local file="$cells/${label}_${layout}_${rv}_${demand}_${scale}.json"
  [ -s "$file" ] && return 0
  case "$label" in
    aim-0.1s) who=(--controller aim --set aim.request_interval_s=0.1) ;;
    aim-1.5s) who=(--controller aim --set aim.request_interval_s=1.5) ;;
    # The lookahead manager without its approach candidate (docs/ordering.md): the hold.
    lookahead_hold) who=(--controller lookahead --set lookahead.approach_blend=0) ;;
    # The approach blend of the constant blend 0 (docs/aim.md), behind each rule's own layer.
    *_blend) who=(--controller "${label%_blend}" --set aim.approach_blend=0.5) ;;
    safe-sac) who=(--run models/safe-sac) ;;
    blend*) who=(--run models/safe-sac --set manager.policy=fixed
                 --set "manager.fixed_action=${label#blend}") ;;
    *) who=(--controller "$label") ;;
  esac
  case "$demand" in
    major-minor) flows=(--demand configs/flows-major-minor.csv) ;;
    *) flows=(--demand "$demand") ;;
  esac
  # MAX_EPISODES=K: K episodes a seed and no more for the lookahead manager (its mixed-traffic
  # cells cost about a minute an episode); the tables mark a cell short of 30,000 crossed.
  local budget=(--min-crossed 30000)
  [ "$label" = lookahead ] && [ -n "${MAX_EPISODES:-}" ] && budget=(--episodes "$MAX_EPISODES")
  "$sacrwb" eval "${who[@]}" --quiet --set "layout.layout=$layout" --set "world.rv_rate=$rv" \
    --set "demand.scale=$scale" "${flows[@]}" --seeds 3 --first-seed 1001 "${budget[@]}" \
    --format json >"$file.tmp" || { rm -f "$file.tmp"; return 1; }
  mv "$file.tmp" "$file"
}
export -f run_eval
export sacrwb cells

# The cells of docs/ordering.md, those that decide most first.
all_cells="shared_1_high_1 dedicated_1_major-minor_1 dedicated_1_high_1.5 dedicated_1_high_1.25
shared_0.5_medium_1 dedicated_0.75_high_1 dedicated_1_high_1 shared_1_medium_1
dedicated_0.75_medium_1 dedicated_0.5_medium_1 shared_0.75_medium_1 dedicated_0.5_high_1
shared_0.75_high_1 shared_0.5_high_1 dedicated_1_medium_1"
rules="order_earliest order_queue order_group order_platoon order_gap order_later"
today="aim aim-0.1s aim-1.5s safe-sac blend-0.5 blend-0.25 blend0"
all_labels="lookahead aim_slots $rules $today fcfs human"
# With the approach blend, in the mixed-traffic cells only: LABELS="$blended" CELLS="...".
blended="lookahead_blend aim_slots_blend aim_blend"
if [ "${1:-}" != --tables-only ]; then
  for label in ${LABELS:-}; do
    for cell in ${CELLS:-$all_cells}; do rm -f "$cells/${label}_${cell}.json"; done
  done
  {
    for cell in ${CELLS:-$all_cells}; do
      for label in ${LABELS:-$all_labels}; do
        case " ${SKIP:-} " in *" $label "*) continue ;; esac
        echo "$label ${cell//_/ }"
      done
    done
  } | xargs -P "${JOBS:-2}" -L 1 bash -c 'run_eval "$@"' _
fi

/usr/bin/python3 scripts/lookahead_tables.py "$cells" "$dir" "${1:-}"
echo "wrote $dir/table.md"
