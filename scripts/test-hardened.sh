#!/usr/bin/env bash
# The hardened test run (CI runs it after the release tests): builds the `hardened` preset
# (clang, AddressSanitizer + UndefinedBehaviorSanitizer, every report fatal), runs the service's
# tests (tests/server, ctest label "server") on it, then fuzzes the request parsers
# (tests/fuzz/fuzz_requests.cpp, docs/service.md "Fuzzing") for FUZZ_SECONDS seconds (default
# 10), or for FUZZ_RUNS inputs when that is set. Fails on any test failure, sanitizer report or
# fuzzer crash; a crash's input is kept in build/hardened/fuzz/ (the corpus the fuzzer grows
# stays there too, for the next run). Only what these need is built: the `pitwall` binary (the
# server's worker), test_server and the fuzz target.
#   scripts/test-hardened.sh                                 # CI: build, tests/server, 10 s fuzz
#   FUZZ_RUNS=1200000 scripts/test-hardened.sh --fuzz-only   # a long fuzz run, no tests
set -euo pipefail
cd "$(dirname "$0")/.."
build=build/hardened
fuzz_seconds=${FUZZ_SECONDS:-10}
fuzz_runs=${FUZZ_RUNS:-}
jobs=${PITWALL_JOBS:-2}
run_tests=1
case "${1:-}" in
  "") ;;
  --fuzz-only) run_tests=0 ;;
  *)
    echo "usage: $0 [--fuzz-only]" >&2
    exit 2
    ;;
esac
started=$(date +%s)
phase_started=$started

phase() {
  local now
  now=$(date +%s)
  echo "test-hardened: $1 ($((now - phase_started)) s)"
  phase_started=$now
}
# Runs a command with its output in a log, shown (its end) only when it fails.
quiet() {
  local log=$1
  shift
  if ! "$@" >"$log" 2>&1; then
    tail -n 60 "$log"
    echo "test-hardened: FAILED: $* (full output: $log)" >&2
    exit 1
  fi
}

mkdir -p "$build"
quiet "$build/configure.log" cmake --preset hardened
quiet "$build/build.log" cmake --build --preset hardened -j "$jobs" \
  --target pitwall test_server fuzz_requests
phase "built pitwall, test_server and fuzz_requests"

# Every report ends the process with an error (the build also stops UBSan from recovering);
# worker processes inherit these.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:check_initialization_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}
if [ "$run_tests" = 1 ]; then
  quiet "$build/ctest-server.log" ctest --preset hardened -L '^server$' --no-tests=error
  phase "tests/server passed under ASan+UBSan ($(grep -Eo 'out of [0-9]+' "$build/ctest-server.log" | tail -n 1 | grep -Eo '[0-9]+') tests)"
fi

# Seeds and dictionary are made afresh from openapi.yaml and data/; the corpus is kept.
fuzz_dir=$build/fuzz
rm -rf "$fuzz_dir/seeds" "$fuzz_dir/tmp" "$fuzz_dir"/crash-* "$fuzz_dir"/leak-* \
  "$fuzz_dir"/timeout-* "$fuzz_dir"/oom-*
mkdir -p "$fuzz_dir/corpus" "$fuzz_dir/seeds" "$fuzz_dir/tmp"
quiet "$fuzz_dir/seeds.log" /usr/bin/python3 tests/fuzz/seed_corpus.py --spec openapi.yaml \
  --data data --shared ../shared --out "$fuzz_dir/seeds" --dict "$fuzz_dir/dict"
if [ -n "$fuzz_runs" ]; then
  budget=(-runs="$fuzz_runs")
else
  budget=(-max_total_time="$fuzz_seconds")
fi
# The target stores files (grids, uploaded tracks) under its own folder of TMPDIR.
if ! TMPDIR=$PWD/$fuzz_dir/tmp "$build/tests/fuzz/fuzz_requests" "${budget[@]}" -max_len=16384 \
  -timeout=20 -rss_limit_mb=4096 -print_final_stats=1 -print_funcs=0 -dict="$fuzz_dir/dict" \
  -artifact_prefix="$fuzz_dir/" "$fuzz_dir/corpus" "$fuzz_dir/seeds" >"$fuzz_dir/fuzz.log" 2>&1; then
  grep -v '^#[0-9]' "$fuzz_dir/fuzz.log" | tail -n 80
  echo "test-hardened: FAILED: fuzz_requests found a crash:" \
    "$(ls "$fuzz_dir"/crash-* "$fuzz_dir"/leak-* "$fuzz_dir"/timeout-* "$fuzz_dir"/oom-* \
      2>/dev/null | tr '\n' ' ')(log: $fuzz_dir/fuzz.log; replay: $build/tests/fuzz/fuzz_requests FILE)" >&2
  exit 1
fi
fuzz_stat() { grep -Eo "stat::$1: *[0-9]+" "$fuzz_dir/fuzz.log" | grep -Eo '[0-9]+$'; }
phase "fuzz_requests: $(fuzz_stat number_of_executed_units) inputs, no crash (peak RSS $(fuzz_stat peak_rss_mb) MB, corpus $(find "$fuzz_dir/corpus" -type f | wc -l) files)"
echo "test-hardened: passed in $(($(date +%s) - started)) s"
