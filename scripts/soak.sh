#!/usr/bin/env bash
# The long soak (docs/safety.md, "Under attack"): configs/soak.toml (every controller but the
# lookahead manager, one intersection and a 4 x 4 grid) as one resumable `compare` in out/soak,
# then results/soak/table.md and cells.csv; and configs/soak-lookahead.toml (the lookahead
# manager, one intersection) in slices of one layout and rv rate, each a resumable `compare` in
# out/soak-lookahead/LAYOUT-rvRATE, then results/soak_lookahead/table.md and cells.csv from the
# slices there (a slice that takes longer than a session can be run alone and its table.csv kept
# in results/soak_lookahead/LAYOUT-rvRATE/). Hours on two cores; run this again to go on where a
# stopped run left off. SACRWB=binary, JOBS=2, ONLY=soak or ONLY=soak-lookahead runs one file,
# SLICES="dedicated-rv0.5 ..." the named slices only, --tables-only writes the tables from what
# is there.
set -euo pipefail
cd "$(dirname "$0")/.."
sacrwb=${SACRWB:-build/src/sacrwb}
only=${ONLY:-soak soak-lookahead}
slices=${SLICES:-}
if [ -z "$slices" ]; then
  for layout in dedicated shared; do
    for rv in 0.25 0.5 0.75 1; do slices+=" $layout-rv$rv"; done
  done
fi
if [ "${1:-}" != --tables-only ]; then
  for name in $only; do
    if [ "$name" = soak ]; then
      "$sacrwb" compare --config configs/soak.toml --out out/soak --jobs "${JOBS:-2}"
      continue
    fi
    for slice in $slices; do
      "$sacrwb" compare --config configs/soak-lookahead.toml --out "out/soak-lookahead/$slice" \
        --set "compare.layouts=${slice%-rv*}" --set "compare.rv_rates=${slice#*-rv}" \
        --jobs "${JOBS:-2}"
      mkdir -p "results/soak_lookahead/$slice"
      cp "out/soak-lookahead/$slice/table.csv" "results/soak_lookahead/$slice/"
    done
  done
fi
if [ -f out/soak/table.csv ]; then
  /usr/bin/python3 scripts/soak_tables.py results/soak out/soak
  echo "wrote results/soak/table.md"
fi
if compgen -G "results/soak_lookahead/*/table.csv" >/dev/null; then
  /usr/bin/python3 scripts/soak_tables.py --title "The long soak: the lookahead manager" \
    results/soak_lookahead results/soak_lookahead/*/
  echo "wrote results/soak_lookahead/table.md"
fi
