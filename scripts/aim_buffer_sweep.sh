#!/usr/bin/env bash
# The sweep behind aim.buffer_s's default: AIM at every buffer, layout, IDM preset and demand,
# 3 seeds (1001-1003), episodes added until >= 30,000 vehicles crossed per cell. Writes
# results/aim_buffer/table.md (about 2 minutes on 2 cores; needs python3 to read the JSON).
set -euo pipefail
cd "$(dirname "$0")/.."
sacrwb=build/src/sacrwb
out=results/aim_buffer/table.md
mkdir -p "$(dirname "$out")"
{
  echo "| buffer_s | layout | idm | demand | collisions | crossed | delay_s | awt_s | throughput_vph |"
  echo "|---|---|---|---|---|---|---|---|---|"
  for b in 0 0.1 0.25 0.5; do for layout in dedicated shared; do for idm in paper realistic; do
    for demand in low medium high; do
      config=()
      [ "$idm" = realistic ] && config=(--config configs/realistic.toml)
      "$sacrwb" eval --controller aim "${config[@]}" --set aim.buffer_s=$b \
        --set layout.layout=$layout --demand $demand --seeds 3 --min-crossed 30000 --format json |
        python3 -c "
import json, sys
d = json.load(sys.stdin)
print(f\"| $b | $layout | $idm | $demand | {d['pooled_collisions']} | {d['pooled_crossed']} | \"
      f\"{d['delay_s']:.2f} | {d['awt_s']:.2f} | {d['throughput_vph']:.0f} |\")"
    done
  done; done; done
} > "$out.tmp"
mv "$out.tmp" "$out"
echo "wrote $out"
