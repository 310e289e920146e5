"""Tables of scripts/lookahead_compare.sh: results/lookahead/{table.csv,table.md}.

Usage: lookahead_tables.py CELLS_DIR OUT_DIR [--tables-only]
"""
import csv
import glob
import json
import os
import sys

cells, out, mode = sys.argv[1], sys.argv[2], (sys.argv[3] if len(sys.argv) > 3 else "")
keys = ["delay_s", "delay_s_ci95", "throughput_vph", "delay_human_s", "delay_human_s_ci95",
        "longest_wait_s", "pooled_min_movement_service", "pooled_service", "pooled_collisions",
        "collisions_controlled", "pooled_crossed", "episodes"]
# The lookahead manager's own counts, absent from the other controllers' cells.
optional = ["lookahead_decisions", "lookahead_blended"]
text = ("controller", "layout", "demand")
if mode == "--tables-only":
    with open(os.path.join(out, "table.csv")) as fh:
        rows = [{k: (v if k in text else float(v)) for k, v in r.items()}
                for r in csv.DictReader(fh)]
else:
    rows = []
    for f in glob.glob(os.path.join(cells, "*.json")):
        label, layout, rv, demand, scale = os.path.basename(f)[:-5].rsplit("_", 4)
        with open(f) as fh:
            d = json.load(fh)
        rows.append(dict(controller=label, layout=layout, rv_rate=float(rv), demand=demand,
                         scale=float(scale), **{k: d[k] for k in keys},
                         **{k: d.get(k, 0.0) for k in optional}))
rules = ["aim_slots", "order_earliest", "order_queue", "order_group", "order_platoon",
         "order_gap", "order_later"]
today = ["aim", "aim-0.1s", "aim-1.5s", "safe-sac", "blend-0.5", "blend-0.25", "blend0"]
# With the approach blend (aim.approach_blend 0.5), mixed-traffic cells only.
blended = ["aim_slots_blend", "aim_blend"]
# The lookahead manager without its approach candidate, and with the blend on its base rule.
variants = ["lookahead_hold", "lookahead_blend"]
order = ["lookahead"] + variants + rules + blended + today + ["fcfs", "human"]
cell_order = ["shared_1_high_1", "dedicated_1_major-minor_1", "dedicated_1_high_1.5",
              "dedicated_1_high_1.25", "shared_0.5_medium_1", "dedicated_0.75_high_1",
              "dedicated_1_high_1", "shared_1_medium_1", "dedicated_0.75_medium_1",
              "dedicated_0.5_medium_1", "shared_0.75_medium_1", "dedicated_0.5_high_1",
              "shared_0.75_high_1", "shared_0.5_high_1", "dedicated_1_medium_1"]


def key(r):
    return f"{r['layout']}_{r['rv_rate']:g}_{r['demand']}_{r['scale']:g}"


rows = [r for r in rows if key(r) in cell_order and r["controller"] in order]
rows.sort(key=lambda r: (cell_order.index(key(r)), order.index(r["controller"])))
if mode != "--tables-only":
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "table.csv.tmp"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    os.replace(os.path.join(out, "table.csv.tmp"), os.path.join(out, "table.csv"))

by_cell = {}
for r in rows:
    by_cell.setdefault(key(r), {})[r["controller"]] = r


def name(r):
    demand = "major/minor" if r["demand"] == "major-minor" else r["demand"]
    scaled = demand if r["scale"] == 1 else f"{r['scale']:g} x {demand}"
    return f"{r['layout']} rv {r['rv_rate']:g} {scaled}"


def pct(a, b):
    return 100 * (a["delay_s"] / b["delay_s"] - 1)


def sig(a, b):
    return "*" if abs(a["delay_s"] - b["delay_s"]) > a["delay_s_ci95"] + b["delay_s_ci95"] else ""


def least(rs, labels):
    """The row of the least delay among `labels` in a cell, None when none was run."""
    return min((rs[k] for k in labels if k in rs), key=lambda r: r["delay_s"], default=None)


def shown(r):
    return f"{r['controller']} {r['delay_s']:.2f} +- {r['delay_s_ci95']:.2f}" if r else "-"


def delay(r):
    """A row's delay +- half-width, marked where it is short of 30,000 crossed; `-`: none."""
    if not r:
        return "-"
    return (f"{r['delay_s']:.2f} +- {r['delay_s_ci95']:.2f}"
            f"{' (capped)' if r['pooled_crossed'] < 30000 else ''}")


def versus(a, other):
    return f"{pct(a, other):+.0f} %{sig(a, other)}" if other else "-"


def human_delay(r, best_today):
    """Human drivers' delay, then the best of today's (`above`: beyond it plus its half-width)."""
    out = f"{r['delay_human_s']:.1f} +- {r['delay_human_s_ci95']:.1f}"
    if best_today:
        bound = best_today["delay_human_s"] + best_today["delay_human_s_ci95"]
        out += (f" ({best_today['delay_human_s']:.1f}"
                f"{', above' if r['delay_human_s'] > bound else ''})")
    return out


def wait_vs_aim(r, rs):
    return (f"{r['longest_wait_s']:.0f} / {rs['aim']['longest_wait_s']:.0f}" if "aim" in rs
            else f"{r['longest_wait_s']:.0f}")


with open(os.path.join(out, "table.md.tmp"), "w") as fh:
    fh.write(
        "Seeds 1001-1003, >= 30,000 crossed per cell (`eval --min-crossed 30000`, no episode "
        "cap); delay is the mean +- Student-t 95 % half-width across seeds. `best of today`: "
        "the least delay of `aim` (request interval 0.5, 0.1 or 1.5 s), the blends -0.5 / "
        "-0.25 / 0 and `safe-sac`; `best rule`: the least of the lookahead manager's candidate "
        "rules alone (`aim_slots` is today's order); `*`: the difference exceeds both "
        "half-widths. `human delay`: the lookahead manager's, then in brackets that of the best "
        "of today (`above`: beyond it plus its half-width). `wait` is the longest wait against `aim`'s; `service`: the least "
        "movement's crossed / arrived, against the cell's overall crossed / arrived. `(capped)`: "
        "the lookahead manager ran 4 episodes a seed (`MAX_EPISODES=4`), short of 30,000 "
        "crossed. `(hold)`: not yet measured with the approach candidate; the row is the "
        "manager without it (`lookahead_hold`, below).\n\n")
    fh.write("| cell | best of today | lookahead (s) | vs today | best rule | vs rule | "
             "human delay (s) | wait / aim's | service (overall) | collisions (controlled) | "
             "crossed |\n|---|---|---|---|---|---|---|---|---|---|---|\n")
    for c in cell_order:
        rs = by_cell.get(c, {})
        # A cell not yet measured with the approach candidate shows the manager without it.
        la = rs.get("lookahead") or rs.get("lookahead_hold")
        if not la:
            continue
        mark = "" if la["controller"] == "lookahead" else " (hold)"
        best_today, best_rule = least(rs, today), least(rs, rules)
        human = human_delay(la, best_today) if la["rv_rate"] < 1 else "-"
        fh.write(f"| {name(la)} | {shown(best_today)} | {la['delay_s']:.2f} +- "
                 f"{la['delay_s_ci95']:.2f}{mark} | {versus(la, best_today)} | {shown(best_rule)} | "
                 f"{versus(la, best_rule)} | {human} | {wait_vs_aim(la, rs)} | "
                 f"{la['pooled_min_movement_service']:.3f} ({la['pooled_service']:.3f}) | "
                 f"{la['pooled_collisions']:.0f} ({la['collisions_controlled']:.0f}) | "
                 f"{la['pooled_crossed']:.0f}{' (capped)' if la['pooled_crossed'] < 30000 else ''}"
                 " |\n")
    pending = [name(by_cell[c]["lookahead_hold"]) for c in cell_order
               if "lookahead_hold" in by_cell.get(c, {}) and "lookahead" not in by_cell[c]]
    if pending:
        fh.write("\nNot yet measured with the approach candidate (rows `(hold)` above): "
                 + ", ".join(pending) + ".\n")
    fh.write("\nThe approach, mixed traffic (docs/ordering.md): the lookahead manager scores "
             "the approach beside human drivers; `lookahead_hold` never does (the hold at the "
             "line, `lookahead.approach_blend=0`), `lookahead_blend` always approaches with "
             "`aim.approach_blend` 0.5; `best blended rule`: `aim_slots_blend`, `aim_blend`. "
             "`-`: not run.\n\n| cell | lookahead (s) | lookahead_hold | vs hold | "
             "lookahead_blend | vs blend | best blended rule | vs rule | decisions with the "
             "blend |\n|---|---|---|---|---|---|---|---|---|\n")
    for c in cell_order:
        rs = by_cell.get(c, {})
        if not any(k in rs for k in variants):
            continue
        la, hold, lb = rs.get("lookahead"), rs.get("lookahead_hold"), rs.get("lookahead_blend")
        best_blended = least(rs, blended)
        ref = la or hold or lb
        share = (f"{100 * la['lookahead_blended'] / la['lookahead_decisions']:.0f} %"
                 if la and la.get("lookahead_decisions") else "-")
        fh.write(f"| {name(ref)} | {delay(la)} | {delay(hold)} | "
                 f"{versus(la, hold) if la else '-'} | {delay(lb)} | "
                 f"{versus(la, lb) if la else '-'} | {shown(best_blended)} | "
                 f"{versus(la, best_blended) if la else '-'} | {share} |\n")
    fh.write("\nEvery controller, delay (s); `-`: not run in this cell:\n\n| cell | "
             + " | ".join(order) + " |\n|---|" + "---|" * len(order) + "\n")
    for c in cell_order:
        rs = by_cell.get(c)
        if not rs:
            continue
        fh.write(f"| {name(next(iter(rs.values())))} | " + " | ".join(
            f"{rs[k]['delay_s']:.2f}" if k in rs else "-" for k in order) + " |\n")
    fh.write("\nHuman drivers' delay (s), mixed traffic:\n\n| cell | "
             + " | ".join(order) + " |\n|---|" + "---|" * len(order) + "\n")
    for c in cell_order:
        rs = by_cell.get(c)
        if not rs or next(iter(rs.values()))["rv_rate"] >= 1:
            continue
        fh.write(f"| {name(next(iter(rs.values())))} | " + " | ".join(
            f"{rs[k]['delay_human_s']:.1f}" if k in rs else "-" for k in order) + " |\n")
os.replace(os.path.join(out, "table.md.tmp"), os.path.join(out, "table.md"))
