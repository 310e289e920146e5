#!/usr/bin/env bash
# Writes the seed corpora of fuzz/corpus/ from the repository's own files: configs, demand
# examples, checkpoints of fresh agents for fuzz/archive_config.toml (build-san/'s
# make_archive_seeds, scripts/sanitize.sh builds it), a tiny run's metrics.csv (build/src/sacrwb)
# and the committed results. Run it again when a format changes; commit what it writes.
set -euo pipefail
cd "$(dirname "$0")/.."
c=fuzz/corpus
rm -rf "$c" && mkdir -p "$c"/{fuzz_config,fuzz_demand,fuzz_run_dir,fuzz_archive,fuzz_results}
for f in configs/*.toml; do cp "$f" "$c/fuzz_config/$(basename "$f")"; done
printf '[sac]\nhidden = 64\n\n--set\nsac.batch=32\nrisk.labels=counterfactual\n' \
  >"$c/fuzz_config/with_overrides.toml"
printf 'time_s,N_GS,S_GS,E_GL\n0,100,100,50\n600,300,200,0\n' >"$c/fuzz_demand/steps.csv"
printf '# a comment\ntime_s,N_GS\n\n0,0\n1e6,3600\n' >"$c/fuzz_demand/late.csv"
printf 'time_s,W_GR,E_GR\n0,10,20\n' >"$c/fuzz_demand/right.csv"

run=$(mktemp -d)
trap 'rm -rf "$run"' EXIT
build/src/sacrwb train --config fuzz/archive_config.toml --out "$run/r" --quiet >/dev/null
build-san/fuzz/make_archive_seeds "$c/fuzz_archive" fuzz/archive_config.toml
python3 - "$run/r" "$c" <<'PY'
import struct, sys, pathlib, zlib
run, corpus = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])

def pack(payload):  # the container of include/sacrwb/core/checkpoint_file.h
    h = b"SACRWBCK" + struct.pack("<IIQI", 2, 0, len(payload), zlib.crc32(payload))
    return h + struct.pack("<I", zlib.crc32(h)) + payload
metrics = (run / "metrics.csv").read_bytes()
def run_dir(name, keep, checkpoint):
    data = bytes([keep]) + struct.pack("<I", len(metrics)) + metrics + checkpoint
    (corpus / "fuzz_run_dir" / name).write_bytes(data)
counters = (corpus / "fuzz_archive" / "counters").read_bytes()
run_dir("container", 1, pack(counters))
run_dir("truncated", 2, pack(counters)[:100])
run_dir("format1", 0, counters)

def results(name, files):
    out = b""
    names = ["metrics.csv", "eval.json", "table.csv", "config.toml", "curves/full.csv",
             "curves/no-bias.csv", "ramp/fcfs.csv", "analysis/attention_l0_h0_raw.csv",
             "analysis/attention_l0_h0_biased.csv", "analysis/attention_l0_h0_bias.csv",
             "analysis/sensitivity.csv", "analysis/full/sensitivity.csv",
             "analysis/risk_eval_reliability.csv", "analysis/risk_eval_sensitivity.csv",
             "runs/full-s1/config.toml"]
    for target, source in files:
        data = pathlib.Path(source).read_bytes()
        lines = data.split(b"\n")[:25]  # small seeds mutate fast
        data = b"\n".join(lines)[:4000]
        out += bytes([names.index(target)]) + struct.pack("<H", len(data)) + data
    (corpus / "fuzz_results" / name).write_bytes(out)
results("run", [("metrics.csv", run / "metrics.csv"), ("config.toml", run / "config.toml")])
results("compare", [("table.csv", "results/compare/table.csv"),
                    ("ramp/fcfs.csv", "results/compare/ramp/idm.csv")])
results("ablation", [("table.csv", "results/ablation/table.csv"),
                     ("curves/full.csv", "results/ablation/curves/full.csv"),
                     ("curves/no-bias.csv", "results/ablation/curves/no-bias.csv"),
                     ("runs/full-s1/config.toml", "results/ablation/runs/full-s1/config.toml")])
a = "results/ablation/runs/full-s1/analysis/"
results("analysis", [("metrics.csv", run / "metrics.csv"),
                     ("analysis/attention_l0_h0_raw.csv", a + "attention_l0_h0_raw.csv"),
                     ("analysis/attention_l0_h0_biased.csv", a + "attention_l0_h0_biased.csv"),
                     ("analysis/attention_l0_h0_bias.csv", a + "attention_l0_h0_bias.csv"),
                     ("analysis/sensitivity.csv", a + "sensitivity.csv")])
r = "results/counterfactual/analysis/observed/"
results("risk_eval", [("metrics.csv", run / "metrics.csv"),
                      ("analysis/risk_eval_reliability.csv", r + "risk_eval_reliability.csv"),
                      ("analysis/risk_eval_sensitivity.csv", r + "risk_eval_sensitivity.csv")])
PY
du -sh "$c"/*
