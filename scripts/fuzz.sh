#!/usr/bin/env bash
# Runs the libFuzzer harnesses of fuzz/ for RUNS inputs each (default 1,000,000) and prints how
# many each ran, in how long, and what it found (docs/checkpoints.md). Uses build-san/
# (scripts/sanitize.sh builds it). New inputs go to OUT/grown/NAME, the input of a finding to
# OUT/findings/, each run's log to OUT/NAME.log (OUT: build-san/fuzz unless SACRWB_FUZZ_OUT).
#
# fuzz_archive feeds LibTorch's archive loader, which crashes on some inputs: it runs in
# libFuzzer's -fork mode, which replaces a worker after a crash, for at most ARCHIVE_SECONDS
# (default 7200). Each input that failed is replayed alone: a failure (a crash, an
# out-of-memory or a timeout) is LibTorch's when the first frame of its stack outside the
# runtimes (sanitizer, libFuzzer, libc, the standard library, new and delete) is in LibTorch;
# an exception that escapes, or any other failure, is ours.
# Usage: scripts/fuzz.sh [RUNS] [NAME...]
# SACRWB_FUZZ_BUILD names another build directory, SACRWB_FUZZ_OUT another directory for the
# logs, findings and grown inputs (default BUILD/fuzz), SACRWB_FUZZ_NO_BUILD=1 skips building
# the harnesses (ctest's short fuzz_archive run, fuzz/CMakeLists.txt, sets all three, so that it
# never touches a campaign's findings).
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-1000000}"
shift || true
names=("$@")
[ "${#names[@]}" -eq 0 ] && names=(fuzz_config fuzz_demand fuzz_run_dir fuzz_results fuzz_archive)
build="${SACRWB_FUZZ_BUILD:-build-san}"
[ -f "$build/build.ninja" ] || [ -f "$build/Makefile" ] || {
  echo "fuzz: $build/ is missing; run scripts/sanitize.sh -L fuzz first" >&2
  exit 2
}
[ -n "${SACRWB_FUZZ_NO_BUILD:-}" ] ||
  cmake --build "$build" --parallel "${SACRWB_JOBS:-2}" --target "${names[@]}"
export ASAN_OPTIONS="detect_leaks=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# The harnesses write small files per input under TMPDIR: a tmpfs there makes them faster.
out="${SACRWB_FUZZ_OUT:-$build/fuzz}"
findings="$out/findings"
mkdir -p "$findings"
status=0

# Inputs a libFuzzer log says it ran: the final count (of one process, or of -fork mode's
# workers together), else the last progress line's.
executed() {
  local n
  n=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$1" | grep -o '[0-9]*$' | tail -1)
  [ -n "$n" ] || n=$(grep -o 'fuzzed for [0-9]* iterations' "$1" | grep -o '[0-9]*' | tail -1)
  [ -n "$n" ] || n=$(grep -o '^#[0-9]*' "$1" | tr -d '#' | tail -1)
  echo "${n:-0}"
}

# "theirs" when the crash in LOG is inside LibTorch, else "ours".
blame() {
  if grep -q 'terminate called after throwing' "$1"; then
    echo ours
    return
  fi
  local frame
  frame=$(sed -n '/==[0-9]*==\(ERROR\| ERROR\)/,$p' "$1" | grep -E '^ +#[0-9]+ ' |
    grep -v -E '__sanitizer|fuzzer::|libc\.so|sysdeps|libstdc\+\+| in std::|__libc|__interceptor|__mem|malloc|operator new|operator delete' |
    head -1 || true)
  if grep -q -E 'libtorch|libc10' <<<"$frame"; then echo theirs; else echo ours; fi
}

fuzz_once() {  # NAME RUNS LOG [extra libFuzzer flags...]
  local n="$1" r="$2" log="$3"
  shift 3
  mkdir -p "$out/grown/$n"
  "$build/fuzz/$n" -runs="$r" -timeout=20 -rss_limit_mb=4096 -print_final_stats=1 \
    -artifact_prefix="$findings/$n-" "$@" "$out/grown/$n" "fuzz/corpus/$n" >"$log" 2>&1
}

for n in "${names[@]}"; do
  start=$(date +%s)
  log="$out/$n.log"
  if [ "$n" != fuzz_archive ]; then
    if fuzz_once "$n" "$runs" "$log" -seed=1; then
      result="no crash, hang or sanitizer report"
    else
      result="FOUND something: see $log and $findings/"
      status=1
    fi
    echo "$n: $(executed "$log") inputs in $(( $(date +%s) - start )) s, $result"
    continue
  fi
  # libFuzzer's -fork mode: worker processes (one per core) that are replaced after a crash,
  # each crash input kept; each is replayed alone afterwards and its stack decides whose it is
  # (so the workers need not symbolize, nor record whole allocation stacks).
  budget="${ARCHIVE_SECONDS:-7200}"
  skips="$out/$n.skips"
  : >"$skips"
  rm -f "$findings/$n-"*
  SACRWB_FUZZ_SKIPS="$(realpath "$skips")" \
    ASAN_OPTIONS="$ASAN_OPTIONS:malloc_context_size=2:symbolize=0" \
    fuzz_once "$n" "$runs" "$log" -seed=1 -fork="${SACRWB_JOBS:-2}" -ignore_crashes=1 \
    -ignore_ooms=1 -ignore_timeouts=1 -max_total_time="$budget" || true
  total=$(executed "$log")
  theirs=0 ours=0 gone=0
  # First every crash input in a child of one process that loaded LibTorch once
  # (SACRWB_FUZZ_REPLAY, fuzz/fuzz_archive.cpp), without symbols: a crash whose faulting frame
  # is inside LibTorch is LibTorch's. The rest, out-of-memory and timeout inputs among them
  # (which need libFuzzer's limits), each in a process of its own with symbols, sorted by
  # blame(). Slow inputs (slow-unit-*) are not failures.
  list="$out/$n.replay"
  find "$findings" -maxdepth 1 -name "$n-*" ! -name '*.log' ! -name '*.status' \
    ! -name "$n-slow-unit-*" | sort >"$list"
  grep -e "/$n-crash-" "$list" >"$list.crashes" || true
  SACRWB_FUZZ_REPLAY="$(realpath "$list.crashes")" ASAN_OPTIONS="$ASAN_OPTIONS:symbolize=0" \
    "$build/fuzz/$n" >/dev/null 2>&1 || true
  while read -r input; do
    if [ "$(cat "$input.status" 2>/dev/null)" = 0 ]; then
      gone=$(( gone + 1 ))  # did not fail alone: LibTorch's state from earlier inputs
      continue
    fi
    if grep -m1 -E '^ +#0 ' "$input.log" 2>/dev/null | grep -q -E 'libtorch|libc10'; then
      theirs=$(( theirs + 1 ))
      continue
    fi
    replay="$input.log"
    # A single allocation over 1 GB (none is legitimate here) is reported at once, with its
    # stack, rather than after filling 4 GB.
    if "$build/fuzz/$n" -timeout=20 -rss_limit_mb=4096 -malloc_limit_mb=1024 "$input" \
      >"$replay" 2>&1; then
      gone=$(( gone + 1 ))
    elif [ "$(blame "$replay")" = ours ]; then
      ours=$(( ours + 1 ))
      echo "$n: sacrwb's code failed on $input (see $replay)"
      status=1
    else
      theirs=$(( theirs + 1 ))
    fi
  done <"$list"
  [ "$total" -ge "$runs" ] || status=1
  echo "$n: $total inputs in $(( $(date +%s) - start )) s, $ours in sacrwb's code," \
    "$theirs inside LibTorch's loader, $gone that did not fail again alone," \
    "$(wc -l <"$skips") skipped where LibTorch made a storage shorter than it reports (see $log)"
done
exit "$status"
