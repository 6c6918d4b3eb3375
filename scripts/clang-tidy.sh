#!/usr/bin/env bash
# Runs clang-tidy with the repository's .clang-tidy over the sources of engine/ api/ storage/
# server/ cli/ (and the headers of those folders that they include), as build/release compiles
# them (its compile_commands.json: configure with `cmake --preset release` or `--preset ci`
# first). Fails on any finding. The checks and why: docs/building.md, "clang-tidy".
#   scripts/clang-tidy.sh [BUILD_DIR] [FILE-REGEX]     (PITWALL_JOBS: parallel runs, default 2)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build=${1:-$root/build/release}
ours="^$root/(engine|api|storage|server|cli)/"
files=${2:-"$ours.*\\.cpp\$"}
jobs=${PITWALL_JOBS:-2}
if [[ ! -f "$build/compile_commands.json" ]]; then
  echo "clang-tidy.sh: no $build/compile_commands.json (configure: cmake --preset release)" >&2
  exit 2
fi
count=$(/usr/bin/python3 -c 'import json, re, sys
print(sum(1 for e in json.load(open(sys.argv[1])) if re.search(sys.argv[2], e["file"])))' \
  "$build/compile_commands.json" "$files")
started=$(date +%s)
# The database holds GCC's command lines: warning flags only GCC knows are not findings.
if ! run-clang-tidy -quiet -p "$build" -j "$jobs" -header-filter="$ours" \
  -extra-arg=-Wno-unknown-warning-option "$files" >"$build/clang-tidy.log" 2>&1; then
  grep -E '(warning|error):' "$build/clang-tidy.log" | sort -u | head -n 100
  echo "clang-tidy.sh: FAILED (full output: $build/clang-tidy.log)" >&2
  exit 1
fi
echo "clang-tidy.sh: $count files clean in $(($(date +%s) - started)) s"
