#!/usr/bin/env bash
# The sweep behind aim.request_interval_s's default: 'aim' at every request interval, both
# layouts, rv_rate 1 and 0.5, low to 1.5 x high demand, on tuning seeds 2001-2003 (the
# comparisons in docs/results.md evaluate on 1001-1003), episodes added until >= 30,000 vehicles
# crossed per cell. Writes results/aim_cadence/table.md and table.csv (about 15 minutes on
# 2 cores; needs python3 to read the JSON). JOBS=N runs N cells at a time (default 2);
# --tables-only rewrites the Markdown tables from table.csv.
set -euo pipefail
cd "$(dirname "$0")/.."
sacrwb=build/src/sacrwb
dir=results/aim_cadence
intervals=${INTERVALS:-"0.1 0.2 0.3 0.4 0.5 0.6 0.7 0.8 1 1.5 2"}
mkdir -p "$dir"
cells=$(mktemp -d)
trap 'rm -rf "$cells"' EXIT

# One cell: INTERVAL LAYOUT RV DEMAND SCALE -> one JSON file.
run_cell() {
  local interval=$1 layout=$2 rv=$3 demand=$4 scale=$5
  "$sacrwb" eval --controller aim --quiet --set "aim.request_interval_s=$interval" \
    --set "layout.layout=$layout" --set "world.rv_rate=$rv" --set "demand.scale=$scale" \
    --demand "$demand" --seeds 3 --first-seed 2001 --min-crossed 30000 --format json \
    >"$cells/${layout}_${rv}_${demand}_${scale}_${interval}.json"
}
export -f run_cell
export sacrwb cells

if [ "${1:-}" != --tables-only ]; then
for interval in $intervals; do for layout in dedicated shared; do for rv in 1 0.5; do
  for cell in "low 1" "medium 1" "high 1" "high 1.25" "high 1.5"; do
    echo "$interval $layout $rv $cell"
  done
done; done; done | xargs -P "${JOBS:-2}" -L 1 bash -c 'run_cell "$@"' _
fi

/usr/bin/python3 - "$cells" "$dir" "${1:-}" <<'EOF'
import csv, glob, json, os, sys
cells, out = sys.argv[1], sys.argv[2]
keys = ["delay_s", "delay_s_ci95", "throughput_vph", "longest_wait_s",
        "pooled_min_movement_service", "pooled_collisions", "pooled_crossed", "guard_requests", "guard_grants",
        "guard_grant_speed_mean_mps", "guard_grant_span_mean_s"]
rows = []
tables_only = sys.argv[3] == "--tables-only"
for f in [] if tables_only else glob.glob(os.path.join(cells, "*.json")):
    layout, rv, demand, scale, interval = os.path.basename(f)[:-5].split("_")
    d = json.load(open(f))
    rows.append(dict(layout=layout, rv_rate=float(rv), demand=demand, scale=float(scale),
                     interval_s=float(interval), **{k: d[k] for k in keys}))
if tables_only:
    with open(os.path.join(out, "table.csv")) as fh:
        rows = [{k: v if k in ("layout", "demand") else float(v) for k, v in r.items()}
                for r in csv.DictReader(fh)]
    for r in rows:
        r["pooled_collisions"] = int(r["pooled_collisions"])
        r["pooled_crossed"] = int(r["pooled_crossed"])
rows.sort(key=lambda r: (r["layout"], -r["rv_rate"], ["low", "medium", "high"].index(r["demand"]),
                         r["scale"], r["interval_s"]))
with open(os.path.join(out, "table.csv.tmp"), "w", newline="") as fh:
    w = csv.DictWriter(fh, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
with open(os.path.join(out, "table.md.tmp"), "w") as fh:
    fh.write("'aim' by request interval: seeds 2001-2003, >= 30,000 crossed per cell; delay is the "
             "mean +- Student-t 95 % half-width across seeds; requests and grants per episode; "
             "grant speed and span (first zone entry to last zone exit of the granted plan) are "
             "means over grants. Best interval of each cell in bold.\n\n")
    fh.write("| layout | rv | demand | interval (s) | delay (s) | throughput (veh/h) | "
             "longest wait (s) | min service | collisions | crossed | requests / grant | "
             "grant speed (m/s) | grant span (s) |\n")
    fh.write("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n")
    best = {}
    for r in rows:
        c = (r["layout"], r["rv_rate"], r["demand"], r["scale"])
        if c not in best or r["delay_s"] < best[c]:
            best[c] = r["delay_s"]
    for r in rows:
        c = (r["layout"], r["rv_rate"], r["demand"], r["scale"])
        demand = r["demand"] if r["scale"] == 1 else f"{r['scale']:g} x {r['demand']}"
        delay = f"{r['delay_s']:.2f} +- {r['delay_s_ci95']:.2f}"
        if r["delay_s"] == best[c]:
            delay = f"**{delay}**"
        fh.write(f"| {r['layout']} | {r['rv_rate']:g} | {demand} | {r['interval_s']:g} | {delay} | "
                 f"{r['throughput_vph']:.0f} | {r['longest_wait_s']:.1f} | "
                 f"{r['pooled_min_movement_service']:.3f} | {r['pooled_collisions']} | "
                 f"{r['pooled_crossed']} | {r['guard_requests'] / max(r['guard_grants'], 1):.2f} | "
                 f"{r['guard_grant_speed_mean_mps']:.2f} | {r['guard_grant_span_mean_s']:.2f} |\n")
# The delay alone, a row per cell and a column per interval (docs/results.md).
intervals = sorted({r["interval_s"] for r in rows})
with open(os.path.join(out, "delay.md.tmp"), "w") as fh:
    fh.write("| layout | rv | demand | " + " | ".join(f"{i:g} s" for i in intervals) + " |\n")
    fh.write("|---|---|---|" + "---|" * len(intervals) + "\n")
    by_cell = {}
    for r in rows:
        by_cell.setdefault((r["layout"], r["rv_rate"], r["demand"], r["scale"]), {})[
            r["interval_s"]] = r["delay_s"]
    for (layout, rv, demand, scale), d in by_cell.items():
        name = demand if scale == 1 else f"{scale:g} x {demand}"
        cells_md = [f"**{d[i]:.2f}**" if d[i] == min(d.values()) else f"{d[i]:.2f}"
                    for i in intervals]
        fh.write(f"| {layout} | {rv:g} | {name} | " + " | ".join(cells_md) + " |\n")
for name in ("table.csv", "table.md", "delay.md"):
    os.replace(os.path.join(out, name + ".tmp"), os.path.join(out, name))
EOF
echo "wrote $dir/table.md"
