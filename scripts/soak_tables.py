"""The long soak's tables (docs/safety.md, "Under attack") from the table.csv of each `compare`
run of scripts/soak.sh: results/soak/table.md (every controller's cells, crossings, collisions
by kind, delay, throughput, least movement service and longest idle box; then every value of
every axis) and results/soak/cells.csv (one row per cell, the columns the tables use).

The lookahead manager's soak runs in slices of one layout and rv rate
(configs/soak-lookahead.toml), each its own COMPARE_DIR; --title names its table.

usage: soak_tables.py [--title TITLE] OUT_DIR [COMPARE_DIR...]
"""
import csv
import os
import sys

MIN_CROSSED = 2000  # a cell's budget, compare.min_crossed of configs/soak.toml
GRIDLOCK_S = 600.0  # vehicles queued before an empty box this long is a gridlock
CELL_COLUMNS = [
    "controller", "layout", "rv_rate", "network", "drivers", "demand", "episodes", "crossed",
    "stop_line_crossings",
    "collisions_controlled", "collisions_human", "delay_s", "throughput_vph",
    "min_movement_service", "longest_idle_box_s"
]
DEMAND_NAMES = {"configs/flows-high-1.25.csv": "1.25 x high"}


def read_cells(dirs):
    cells = []
    for d in dirs:
        path = os.path.join(d, "table.csv")
        if not os.path.exists(path):
            print(f"soak_tables.py: {path} missing, left out", file=sys.stderr)
            continue
        with open(path, newline="") as f:
            for row in csv.DictReader(f):
                row["demand"] = DEMAND_NAMES.get(row["demand"], row["demand"])
                cells.append(row)
    return cells


def num(row, key):
    v = row.get(key, "")
    return float(v) if v not in ("", None) else float("nan")


def stop_line_crossings(row):
    """Every stop-line crossing of the cell: on a grid a trip crosses several intersections
    (`crossings` is their mean per episode), on one intersection each crossed vehicle once."""
    per_episode = row.get("crossings", "")
    if row.get("network", "1x1") == "1x1" or per_episode in ("", None):
        return int(row["crossed"])
    return round(float(per_episode) * int(row["episodes"]))


def summarize(rows):
    idle = [num(r, "longest_idle_box_s") for r in rows]
    idle = [x for x in idle if x == x]
    return {
        "cells": len(rows),
        "short": sum(int(r["crossed"]) < MIN_CROSSED for r in rows),
        "crossed": sum(int(r["crossed"]) for r in rows),
        "stop_line": sum(stop_line_crossings(r) for r in rows),
        "controlled": sum(int(r["collisions_controlled"]) for r in rows),
        "human": sum(int(r["collisions_human"]) for r in rows),
        "delay": sum(num(r, "delay_s") for r in rows) / len(rows),
        "throughput": sum(num(r, "throughput_vph") for r in rows) / len(rows),
        "service": min(num(r, "min_movement_service") for r in rows),
        "idle": max(idle) if idle else float("nan"),
        "idle_cells": len(idle),
    }


def ordered(values):
    seen = []
    for v in values:
        if v not in seen:
            seen.append(v)
    return seen


def main():
    args = sys.argv[1:]
    title = "The long soak"
    if args[:1] == ["--title"]:
        title, args = args[1], args[2:]
    out, dirs = args[0], args[1:]
    cells = read_cells(dirs)
    if not cells:
        sys.exit("soak_tables.py: no cells")
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "cells.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CELL_COLUMNS)
        for r in cells:
            r["stop_line_crossings"] = stop_line_crossings(r)
            w.writerow([r.get(c, "") for c in CELL_COLUMNS])

    total = summarize(cells)
    lines = [
        f"# {title}",
        "",
        f"{total['cells']} cells, {total['crossed']:,} vehicles crossed (on the 4 x 4 grid: trips "
        f"through the network), {total['stop_line']:,} stop-line crossings, "
        f"{total['controlled']} collisions involving a controlled vehicle, {total['human']} "
        f"between two human drivers; {total['short']} cells short of {MIN_CROSSED:,} crossed; "
        f"the longest stretch with vehicles queued before an empty box {total['idle']:.1f} s "
        f"(a gridlock would be {GRIDLOCK_S:.0f} s). Seeds 1001-1003, `sacrwb compare` "
        "(scripts/soak.sh); delay and throughput are means over a controller's cells, the "
        "movement service its lowest cell's (the share of a movement's arrivals that crossed; "
        "an adversary may be slow), the idle box its worst episode's.",
        "",
        "| controller | cells | crossed | stop-line crossings | collisions, controlled | "
        "collisions, human-human | delay s | throughput veh/h | least min_movement_service | "
        "longest idle box s |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in ordered(r["controller"] for r in cells):
        s = summarize([r for r in cells if r["controller"] == c])
        lines.append(f"| `{c}` | {s['cells']} | {s['crossed']:,} | {s['stop_line']:,} | "
                     f"{s['controlled']} | "
                     f"{s['human']} | {s['delay']:.1f} | {s['throughput']:.0f} | "
                     f"{s['service']:.3f} | {s['idle']:.1f} |")
    lines += [
        "",
        "Every value of every axis, over every controller:",
        "",
        "| axis | value | cells | crossed | stop-line crossings | collisions, controlled | "
        "longest idle box s |",
        "|---|---|---|---|---|---|---|",
    ]
    for axis in ["layout", "rv_rate", "network", "drivers", "demand"]:
        for v in ordered(r.get(axis, "") for r in cells):
            s = summarize([r for r in cells if r.get(axis, "") == v])
            lines.append(f"| {axis} | {v} | {s['cells']} | {s['crossed']:,} | {s['stop_line']:,} | "
                         f"{s['controlled']} | {s['idle']:.1f} |")
    with open(os.path.join(out, "table.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
