#!/usr/bin/env bash
# The long soak (docs/safety.md, "Under attack"): configs/soak.toml (every controller but the
# lookahead manager, one intersection and a 4 x 4 grid) and configs/soak-lookahead.toml (the
# lookahead manager, one intersection), each a resumable `compare` in out/soak and
# out/soak-lookahead (run this again to go on where a stopped run left off), then
# results/soak/table.md and cells.csv. Hours on two cores; SACRWB=binary, JOBS=2,
# ONLY=soak or ONLY=soak-lookahead runs one file, --tables-only writes the tables from what is
# there.
set -euo pipefail
cd "$(dirname "$0")/.."
sacrwb=${SACRWB:-build/src/sacrwb}
if [ "${1:-}" != --tables-only ]; then
  for name in ${ONLY:-soak soak-lookahead}; do
    "$sacrwb" compare --config "configs/$name.toml" --out "out/$name" --jobs "${JOBS:-2}"
  done
fi
/usr/bin/python3 scripts/soak_tables.py results/soak out/soak out/soak-lookahead
echo "wrote results/soak/table.md"
