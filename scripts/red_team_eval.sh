#!/usr/bin/env bash
# The red team against the scripted adversaries (docs/safety.md, "Under attack"): every policy
# behind the learned manager's safety layer on both layouts, rv 1 and 0.5, medium and high
# demand, seeds 1001-1003, >= MIN_CROSSED (12,500) crossed per cell, so that each policy passes
# >= 100,000 crossings in all. Cells are kept in out/red-team-cells and skipped when present
# (a stopped run resumes); POLICIES="a b" runs only those. Writes results/red-team/table.md and
# table.csv.
set -euo pipefail
cd "$(dirname "$0")/.."
sacrwb=${SACRWB:-build/src/sacrwb}
cells=out/red-team-cells
dir=results/red-team
mkdir -p "$cells" "$dir"

run_eval() {
  local policy=$1 layout=$2 rv=$3 demand=$4 who=()
  local file="$cells/${policy}_${layout}_${rv}_${demand}.json"
  [ -s "$file" ] && return 0
  case "$policy" in
    red-team) who=(--run models/red-team) ;;
    safe-sac) who=(--run models/safe-sac) ;;
    *) who=(--run models/safe-sac --set "manager.policy=$policy") ;;
  esac
  "$sacrwb" eval "${who[@]}" --quiet --set "layout.layout=$layout" --set "world.rv_rate=$rv" \
    --demand "$demand" --seeds 3 --first-seed 1001 --min-crossed "${MIN_CROSSED:-12500}" \
    --format json >"$file.tmp" || { rm -f "$file.tmp"; return 1; }
  mv "$file.tmp" "$file"
}
export -f run_eval
export sacrwb cells

policies="red-team random bang-bang full-throttle brake-then-throttle safe-sac"
{
  for policy in ${POLICIES:-$policies}; do
    for layout in dedicated shared; do
      for rv in 1 0.5; do
        for demand in medium high; do echo "$policy $layout $rv $demand"; done
      done
    done
  done
} | xargs -P "${JOBS:-2}" -L 1 bash -c 'run_eval "$@"' _

/usr/bin/python3 - "$cells" "$dir" $policies <<'EOF'
import csv, glob, json, os, sys

cells, out, policies = sys.argv[1], sys.argv[2], sys.argv[3:]
rows = []
for policy in policies:
    for path in sorted(glob.glob(f"{cells}/{policy}_*.json")):
        rest = os.path.basename(path)[len(policy) + 1:-5].split("_")
        if len(rest) != 3:
            continue
        d = json.load(open(path))
        crossed = d["crossed"]
        rows.append({
            "policy": policy, "layout": rest[0], "rv_rate": rest[1], "demand": rest[2],
            "crossed": d["pooled_crossed"], "episodes": d["episodes"],
            "collisions_controlled": round(d["collisions_controlled"] * d["episodes"]),
            "collisions": d["pooled_collisions"],
            # per episode means: their ratio is near misses per 1,000 crossed
            "near_misses_per_1000": 1000.0 * d["pet_events"] / crossed if crossed else 0.0,
            "least_pet_s": d["min_pet_s"], "delay_s": d["delay_s"],
            "throughput_vph": d["throughput_vph"],
            "min_movement_service": d["pooled_min_movement_service"],
            "longest_wait_s": d["pooled_longest_wait_s"],
            "longest_idle_box_s": d["longest_idle_box_s"],
        })
with open(f"{out}/table.csv", "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0].keys()) if rows else ["policy"])
    w.writeheader()
    w.writerows(rows)
lines = [
    "Written by `scripts/red_team_eval.sh` (docs/safety.md, \"Under attack\"): seeds 1001-1003,"
    " >= 12,500 crossed per cell. Near misses: passes through a shared conflict zone with"
    " post-encroachment time below 1.5 s, per 1,000 crossed; least PET: the mean over episodes"
    " of each episode's smallest; the longest empty box: the longest stretch of any episode with"
    " vehicles queued and nobody in the box (a gridlock would show there).",
    "",
    "| policy | layout | rv | demand | crossed | controlled collisions | near misses / 1,000 |"
    " least PET (s) | delay (s) | veh/h | min movement service | longest wait (s) |"
    " longest empty box with a queue (s) |",
    "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
]
for r in rows:
    lines.append(
        f"| {r['policy']} | {r['layout']} | {r['rv_rate']} | {r['demand']} | {r['crossed']:,} |"
        f" {r['collisions_controlled']} | {r['near_misses_per_1000']:.1f} |"
        f" {r['least_pet_s']:.2f} | {r['delay_s']:.1f} | {r['throughput_vph']:.0f} |"
        f" {r['min_movement_service']:.3f} | {r['longest_wait_s']:.0f} |"
        f" {r['longest_idle_box_s']:.1f} |")
lines += ["", "| policy | crossed | controlled collisions | near misses / 1,000 (mean of cells) |",
          "|---|---|---|---|"]
for policy in policies:
    mine = [r for r in rows if r["policy"] == policy]
    if not mine:
        continue
    lines.append(
        f"| {policy} | {sum(r['crossed'] for r in mine):,} |"
        f" {sum(r['collisions_controlled'] for r in mine)} |"
        f" {sum(r['near_misses_per_1000'] for r in mine) / len(mine):.1f} |")
open(f"{out}/table.md", "w").write("\n".join(lines) + "\n")
EOF
echo "wrote $dir/table.md"
