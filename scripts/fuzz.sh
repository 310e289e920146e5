#!/usr/bin/env bash
# Runs the libFuzzer harnesses of fuzz/ for RUNS inputs each (default 1,000,000) and prints how
# many each ran, in how long, and what it found (docs/checkpoints.md). Uses build-san/
# (scripts/sanitize.sh builds it). New inputs go to build-san/fuzz/grown/NAME, the input of a
# finding to build-san/fuzz/findings/, each run's log to build-san/fuzz/NAME.log.
#
# fuzz_archive feeds LibTorch's archive loader, which crashes on some inputs: it is restarted
# after each crash, for at most ARCHIVE_SECONDS (default 1800) in all. A crash is LibTorch's
# (a crash, an out-of-memory or a timeout) when the first frame of its stack outside the
# runtimes (sanitizer, libFuzzer, libc, the standard library) is in LibTorch; an exception that
# escapes, or any other crash, is ours.
# Usage: scripts/fuzz.sh [RUNS] [NAME...]
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-1000000}"
shift || true
names=("$@")
[ "${#names[@]}" -eq 0 ] && names=(fuzz_config fuzz_demand fuzz_run_dir fuzz_results fuzz_archive)
[ -f build-san/build.ninja ] || [ -f build-san/Makefile ] || {
  echo "fuzz: build-san/ is missing; run scripts/sanitize.sh -L fuzz first" >&2
  exit 2
}
cmake --build build-san --parallel "${SACRWB_JOBS:-2}" --target "${names[@]}"
export ASAN_OPTIONS="detect_leaks=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# The harnesses write small files per input under TMPDIR: a tmpfs there makes them faster.
findings=build-san/fuzz/findings
mkdir -p "$findings"
status=0

# Inputs a libFuzzer log says it ran: the final count, else the last progress line's.
executed() {
  local n
  n=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$1" | grep -o '[0-9]*$' | tail -1)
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
    grep -v -E '__sanitizer|fuzzer::|libc\.so|sysdeps|libstdc\+\+| in std::|__libc|__interceptor|__mem|malloc|operator new' |
    head -1 || true)
  if grep -q -E 'libtorch|libc10' <<<"$frame"; then echo theirs; else echo ours; fi
}

fuzz_once() {  # NAME RUNS LOG [extra libFuzzer flags...]
  local n="$1" r="$2" log="$3"
  shift 3
  mkdir -p "build-san/fuzz/grown/$n"
  build-san/fuzz/"$n" -runs="$r" -timeout=20 -rss_limit_mb=4096 -print_final_stats=1 \
    -artifact_prefix="$findings/$n-" "$@" "build-san/fuzz/grown/$n" "fuzz/corpus/$n" >"$log" 2>&1
}

for n in "${names[@]}"; do
  start=$(date +%s)
  log="build-san/fuzz/$n.log"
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
  budget="${ARCHIVE_SECONDS:-1800}"
  total=0 theirs=0 ours=0 seed=1
  : >"$log"
  while [ "$total" -lt "$runs" ]; do
    left=$(( budget - ($(date +%s) - start) ))
    [ "$left" -gt 0 ] || break
    one="build-san/fuzz/$n.$seed.log"
    if fuzz_once "$n" "$(( runs - total ))" "$one" -seed="$seed" -max_total_time="$left"; then
      crashed=0
    else
      crashed=1
    fi
    total=$(( total + $(executed "$one") ))
    cat "$one" >>"$log"
    if [ "$crashed" -eq 1 ]; then
      if [ "$(blame "$one")" = ours ]; then
        ours=$(( ours + 1 ))
        status=1
        break
      fi
      theirs=$(( theirs + 1 ))
    fi
    rm -f "$one"
    seed=$(( seed + 1 ))
  done
  echo "$n: $total inputs in $(( $(date +%s) - start )) s, $ours in sacrwb's code," \
    "$theirs inside LibTorch's loader (see $log)"
done
exit "$status"
