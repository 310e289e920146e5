#!/usr/bin/env bash
# Installs every Debian package sacrwb needs (docs/architecture.md). Idempotent and
# non-interactive: packages already present are skipped, so a second run is quick.
#   bash scripts/setup.sh          what the build, the tests and the main job need
#   bash scripts/setup.sh python   that, plus torch for Python and SUMO's TraCI client for the
#                                  Python examples and bench/python_steps.py (docs/python.md)
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config clang-format
  libtorch-dev libopenblas0-pthread   # LibTorch; OpenBLAS, or LibTorch runs on the reference BLAS
  libgloo-dev                         # c10d's Gloo backend for data-parallel training
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev libspdlog-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  sumo                                # second backend (libsumo) and netconvert
  gnuplot-nox                         # figures
  chromium                            # browser test of the replay page
  clang libclang-rt-14-dev llvm       # sanitizer build and libFuzzer (scripts/sanitize.sh)
  pybind11-dev python3-dev python3-numpy python3-pytest   # the Python module (docs/python.md)
  python3-venv python3-pip python3-setuptools python3-wheel python3-build   # pip install . (docs/install.md)
  file                                # the Debian package's dependency scan (CPack)
)
case "${1:-}" in
  "") ;;
  python) packages+=(python3-torch sumo-tools) ;;
  *) echo "setup: unknown argument '$1' (allowed: python)" >&2; exit 2 ;;
esac

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "setup: done"
