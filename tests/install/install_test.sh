#!/usr/bin/env bash
# Installed sacrwb, used from outside the source and build trees (docs/install.md):
#   1. `cmake --install` into a temporary prefix: the CLI finds the shipped models there and
#      evaluates one as the build tree's CLI does; no RUNPATH into the checkout or build tree;
#   2. the downstream examples (examples/downstream) configured with find_package(sacrwb)
#      against that prefix and built: aim_episode's episode equal to `sacrwb simulate`'s, and
#      policy_episode running the prefix's models/safe-sac through sacrwb::experiment;
#   3. `pip install .` into a venv (reusing this build), and the rollout example run with that
#      module from another directory with PYTHONPATH unset, equal to the build tree's module;
#      the prefix's module equal too; a wheel with `python3 -m build`;
#   4. the Debian package: its files and its Depends.
# Usage: install_test.sh SOURCE_DIR BUILD_DIR SCRATCH_DIR
set -euo pipefail
src=$(realpath "$1") build=$(realpath "$2") scratch=$3
rm -rf "$scratch" && mkdir -p "$scratch" && scratch=$(realpath "$scratch")
unset PYTHONPATH SACRWB_DATA_PATH
python=/usr/bin/python3
fail() { echo "install_test: $*" >&2; exit 1; }
step() { echo "== $* ($SECONDS s)"; }

step "cmake --install"
prefix=$scratch/prefix
cmake --install "$build" --prefix "$prefix" >"$scratch/install.log"
cli=$prefix/bin/sacrwb
module=$(ls "$prefix"/lib/python3/dist-packages/sacrwb.cpython-*.so)
for f in "$cli" "$module"; do
  if readelf -d "$f" | grep -E 'R(UN)?PATH' | grep -qF -e "$src" -e "$build"; then
    fail "$f has a RUNPATH into the checkout or build tree: $(readelf -d "$f" | grep PATH)"
  fi
done
"$cli" --version | grep -qE '^sacrwb [0-9.]+ \(commit [^)]+\)$' || fail "--version: $("$cli" --version)"

# The installed CLI, run from elsewhere, finds models/ in PREFIX/share/sacrwb and evaluates it
# as the build tree's CLI does from the checkout.
eval_args=(eval --run models/safe-sac --seeds 1 --episodes 1 --steps 60 --format json)
(cd "$scratch" && "$cli" "${eval_args[@]}" --quiet >installed_eval.json)
(cd "$src" && "$build/src/sacrwb" "${eval_args[@]}" --quiet >"$scratch/build_eval.json")
"$python" - "$scratch/installed_eval.json" "$scratch/build_eval.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
for key in ("delay_s", "crossed", "collisions", "throughput_vph"):
    assert a[key] == b[key], (key, a[key], b[key])
PY
set +e
(cd "$scratch" && "$cli" eval --run models/no-such-model --steps 5 2>missing.err)
status=$?
set -e
[ "$status" -eq 2 ] || fail "a missing model: exit $status, expected 2"
grep -qF "$prefix/share/sacrwb" "$scratch/missing.err" ||
  fail "a missing model's error does not name where it looked: $(cat "$scratch/missing.err")"

step "downstream example against the prefix"
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
cmake -S "$src/examples/downstream" -B "$scratch/downstream" "${generator[@]}" \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >"$scratch/downstream.log"
cmake --build "$scratch/downstream" >>"$scratch/downstream.log"
(cd "$scratch" && downstream/aim_episode 1 300 >aim_episode.txt)
"$build/src/sacrwb" simulate --controller aim --seed 1 --steps 300 --format json \
  >"$scratch/simulate.json"
"$python" - "$scratch/aim_episode.txt" "$scratch/simulate.json" <<'PY'
import json, math, sys
lines = open(sys.argv[1]).read().split("\n")
ours = dict(l.split(" ", 1) for l in lines[1:] if l)
cli = json.load(open(sys.argv[2]))
assert float(ours["crossed"]) > 50, ours
for key in ("delay_s", "crossed", "arrived", "collisions", "throughput_vph"):
    # The JSON rounds a few figures (throughput to whole veh/h).
    assert math.isclose(float(ours[key]), cli[key], rel_tol=1e-9), (key, ours[key], cli[key])
PY
# The shipped learned manager through sacrwb::experiment (LibTorch found by the package).
(cd "$scratch" && downstream/policy_episode >policy_episode.txt)
grep -qF "$prefix/share/sacrwb/models/safe-sac" "$scratch/policy_episode.txt" ||
  fail "policy_episode did not read the prefix's model: $(head -1 "$scratch/policy_episode.txt")"
grep -qx 'collisions_controlled 0' "$scratch/policy_episode.txt" || fail "policy_episode collided"
awk '$1 == "crossed" && $2 > 50 {ok = 1} END {exit !ok}' "$scratch/policy_episode.txt" ||
  fail "policy_episode: too few crossed"

step "pip install . into a venv"
"$python" -m venv --system-site-packages "$scratch/venv"
(cd "$src" && SACRWB_BUILD_DIR=$build "$scratch/venv/bin/pip" install --quiet --no-index \
  --no-build-isolation --no-deps . >"$scratch/pip.log" 2>&1) || { cat "$scratch/pip.log"; fail "pip install"; }
rollout=("$src/examples/downstream/rollout.py" 2 60)
(cd "$scratch" && "$scratch/venv/bin/python" "${rollout[@]}" >venv_rollout.txt)
(cd "$scratch" && PYTHONPATH=$(dirname "$module") "$python" "${rollout[@]}" >prefix_rollout.txt)
(cd "$src" && PYTHONPATH=$build/python "$python" "${rollout[@]}" >"$scratch/build_rollout.txt")
grep -qF "$scratch/venv/lib/" "$scratch/venv_rollout.txt" || fail "the venv did not import its own module"
for f in venv_rollout prefix_rollout; do
  diff <(tail -n +2 "$scratch/$f.txt") <(tail -n +2 "$scratch/build_rollout.txt") ||
    fail "$f differs from the build tree's module"
done
grep -q '^actions_sha256 ' "$scratch/venv_rollout.txt" || fail "the rollout printed no actions"
(cd "$src" && SACRWB_BUILD_DIR=$build "$python" -m build --no-isolation --wheel \
  --outdir "$scratch/dist" . >"$scratch/wheel.log" 2>&1) || { cat "$scratch/wheel.log"; fail "wheel"; }
wheel=$(ls "$scratch"/dist/sacrwb-*.whl)
"$python" - "$wheel" <<'PY'
import sys, zipfile
names = zipfile.ZipFile(sys.argv[1]).namelist()
for want in ("sacrwb.cpython-", "sacrwb_numpy.py", "/data/share/sacrwb/models/safe-sac/config.toml",
             "/data/share/sacrwb/configs/quick.toml"):
    assert any(want in n for n in names), (want, names[:20])
PY

step "the Debian package"
"${CPACK:-cpack}" --config "$build/CPackConfig.cmake" -B "$scratch/deb" >"$scratch/cpack.log"
deb=$(ls "$scratch"/deb/sacrwb_*_amd64.deb)
dpkg-deb -c "$deb" | awk '{print $6}' >"$scratch/deb_files.txt"
for want in ./usr/bin/sacrwb ./usr/share/sacrwb/models/safe-sac/config.toml \
  ./usr/share/sacrwb/configs/quick.toml ./usr/lib/cmake/sacrwb/sacrwbConfig.cmake \
  ./usr/lib/libsacrwb_control.a ./usr/include/sacrwb/core/version.h \
  ./usr/share/doc/sacrwb/copyright ./usr/share/man/man1/sacrwb.1.gz; do
  grep -qxF "$want" "$scratch/deb_files.txt" || fail "$deb lacks $want"
done
grep -qE '^\./usr/lib/python3/dist-packages/sacrwb\.cpython-.*\.so$' "$scratch/deb_files.txt" ||
  fail "$deb lacks the Python module"
depends=$(dpkg-deb -f "$deb" Depends)
for want in sumo gnuplot-nox python3-numpy libopenblas0-pthread libtorch libc6; do
  grep -qE "(^|, )$want" <<<"$depends" || fail "Depends lacks $want: $depends"
done
step "done"
