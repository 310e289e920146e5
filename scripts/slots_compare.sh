#!/usr/bin/env bash
# 'aim_slots' against the tuned rules on one protocol: seeds 1001-1003, episodes added until
# >= 30,000 vehicles crossed per cell, every controller on the same cells:
# both layouts at rv_rate 0.5, 0.75 and 1, medium and high demand, and the dedicated layout at
# rv 1 with 1.25 x and 1.5 x high demand. 'aim' runs at its default request interval (0.5 s) and
# at 0.1 and 1.5 s, the best intervals of the other cells of the sweep (docs/aim.md); the
# learned manager (models/safe-sac) and its constant blends -0.5 / -0.25 / 0 with the shipped
# model's layer. Writes results/slots/table.csv and table.md (about 40 minutes on 2 cores;
# python3 reads the JSON). Each evaluation is kept in out/slots-cells/ and not run again, so an
# interrupted run resumes; LABELS="a b" runs those controllers afresh (the others' cells are
# kept); JOBS=N runs N evaluations at a time (default 2); --tables-only rewrites table.md from
# table.csv.
set -euo pipefail
cd "$(dirname "$0")/.."
sacrwb=build/src/sacrwb
dir=results/slots
mkdir -p "$dir"
cells=out/slots-cells
mkdir -p "$cells"

# One evaluation: LABEL LAYOUT RV DEMAND SCALE -> one JSON file, written whole or not at all.
run_eval() {
  local label=$1 layout=$2 rv=$3 demand=$4 scale=$5 who=()
  local file="$cells/${label}_${layout}_${rv}_${demand}_${scale}.json"
  [ -s "$file" ] && return 0
  case "$label" in
    aim | aim_slots | fcfs | human) who=(--controller "$label") ;;
    aim-0.1s) who=(--controller aim --set aim.request_interval_s=0.1) ;;
    aim-1.5s) who=(--controller aim --set aim.request_interval_s=1.5) ;;
    safe-sac) who=(--run models/safe-sac) ;;
    blend*) who=(--run models/safe-sac --set manager.policy=fixed
                 --set "manager.fixed_action=${label#blend}") ;;
  esac
  "$sacrwb" eval "${who[@]}" --quiet --set "layout.layout=$layout" --set "world.rv_rate=$rv" \
    --set "demand.scale=$scale" --demand "$demand" --seeds 3 --first-seed 1001 \
    --min-crossed 30000 --format json >"$file.tmp"
  mv "$file.tmp" "$file"
}
export -f run_eval
export sacrwb cells

all_labels="aim_slots aim aim-0.1s aim-1.5s fcfs human safe-sac blend-0.5 blend-0.25 blend0"
if [ "${1:-}" != --tables-only ]; then
  for label in ${LABELS:-}; do
    rm -f "$cells/${label}_dedicated_"*.json "$cells/${label}_shared_"*.json
  done
  {
    for label in ${LABELS:-$all_labels}; do
      for layout in dedicated shared; do for rv in 1 0.75 0.5; do for demand in medium high; do
        echo "$label $layout $rv $demand 1"
      done; done; done
      echo "$label dedicated 1 high 1.25"
      echo "$label dedicated 1 high 1.5"
    done
  } | xargs -P "${JOBS:-2}" -L 1 bash -c 'run_eval "$@"' _
fi

/usr/bin/python3 - "$cells" "$dir" "${1:-}" <<'EOF'
import csv, glob, json, math, os, sys
cells, out, mode = sys.argv[1], sys.argv[2], sys.argv[3]
keys = ["delay_s", "delay_s_ci95", "throughput_vph", "delay_human_s", "delay_human_s_ci95",
        "longest_wait_s", "pooled_min_movement_service", "pooled_service", "pooled_collisions",
        "collisions_controlled", "pooled_crossed", "episodes"]
if mode == "--tables-only":
    with open(os.path.join(out, "table.csv")) as fh:
        text = ("controller", "layout", "demand")
        rows = [{k: (v if k in text else float(v)) for k, v in r.items()}
                for r in csv.DictReader(fh)]
else:
    rows = []
    for f in glob.glob(os.path.join(cells, "*.json")):
        label, layout, rv, demand, scale = os.path.basename(f)[:-5].rsplit("_", 4)
        d = json.load(open(f))
        rows.append(dict(controller=label, layout=layout, rv_rate=float(rv), demand=demand,
                         scale=float(scale), **{k: d[k] for k in keys}))
order = ["aim_slots", "aim", "aim-0.1s", "aim-1.5s", "fcfs", "human", "safe-sac", "blend-0.5",
         "blend-0.25", "blend0"]
cell_of = lambda r: (r["layout"], -r["rv_rate"], r["demand"] != "medium", r["scale"])
rows.sort(key=lambda r: (cell_of(r), order.index(r["controller"])))
if mode != "--tables-only":
    with open(os.path.join(out, "table.csv.tmp"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    os.replace(os.path.join(out, "table.csv.tmp"), os.path.join(out, "table.csv"))
# The best of today's controllers in each cell: aim at any interval, the blends, safe-sac.
today = {"aim", "aim-0.1s", "aim-1.5s", "safe-sac", "blend-0.5", "blend-0.25", "blend0"}
with open(os.path.join(out, "table.md.tmp"), "w") as fh:
    fh.write("Seeds 1001-1003, >= 30,000 crossed per cell; delay is the mean +- Student-t 95 % "
             "half-width across seeds; `vs best` is aim_slots' delay against the best of `aim` "
             "(any interval), the blends and `safe-sac` in the cell (negative: aim_slots waits "
             "less), `*` where the difference exceeds both half-widths.\n\n")
    fh.write("| cell | best of today | its delay (s) | aim_slots delay (s) | vs best | "
             "aim_slots veh/h | human delay (s) | longest wait (s) | min service | "
             "collisions | crossed |\n|---|---|---|---|---|---|---|---|---|---|---|\n")
    by_cell = {}
    for r in rows:
        by_cell.setdefault(cell_of(r), {})[r["controller"]] = r
    for c, rs in by_cell.items():
        if "aim_slots" not in rs:
            continue
        s = rs["aim_slots"]
        best = min((r for k, r in rs.items() if k in today), key=lambda r: r["delay_s"])
        gap = s["delay_s"] / best["delay_s"] - 1
        sig = abs(s["delay_s"] - best["delay_s"]) > s["delay_s_ci95"] + best["delay_s_ci95"]
        name = (f"{s['layout']} rv {s['rv_rate']:g} "
                + (s["demand"] if s["scale"] == 1 else f"{s['scale']:g} x {s['demand']}"))
        human = f"{s['delay_human_s']:.1f}" if s["rv_rate"] < 1 else "-"
        fh.write(f"| {name} | {best['controller']} | {best['delay_s']:.2f} +- "
                 f"{best['delay_s_ci95']:.2f} | {s['delay_s']:.2f} +- {s['delay_s_ci95']:.2f} | "
                 f"{100 * gap:+.0f} %{'*' if sig else ''} | {s['throughput_vph']:.0f} | {human} | "
                 f"{s['longest_wait_s']:.0f} | {s['pooled_min_movement_service']:.3f} | "
                 f"{s['pooled_collisions']:.0f}"
                 f"{' (controlled)' if s['collisions_controlled'] > 0 else ''} | "
                 f"{s['pooled_crossed']:.0f} |\n")
    fh.write("\nEvery controller, delay (s):\n\n| cell | " + " | ".join(order) + " |\n|---|"
             + "---|" * len(order) + "\n")
    for c, rs in by_cell.items():
        s = next(iter(rs.values()))
        name = (f"{s['layout']} rv {s['rv_rate']:g} "
                + (s["demand"] if s["scale"] == 1 else f"{s['scale']:g} x {s['demand']}"))
        fh.write(f"| {name} | " + " | ".join(
            f"{rs[k]['delay_s']:.2f}" if k in rs else "-" for k in order) + " |\n")
os.replace(os.path.join(out, "table.md.tmp"), os.path.join(out, "table.md"))
EOF
echo "wrote $dir/table.md"
