#!/usr/bin/env bash
# Derives the built-in tracks data/tracks/{bahrain,spa}.json from the public racing lines in
# ../shared/tracks/racelines (TUMFTM/racetrack-database, LGPL-3.0; never copied into the repo).
# The derivation is deterministic: re-running this script reproduces the committed files byte
# for byte (tests/engine/track/builtin_test.cpp checks it). Pit-lane positions: docs/tracks.md.
#
# Usage: scripts/derive-builtin-tracks.sh [BUILD_DIR | PATH/TO/pitwall]
#        (default: build/release/cli/pitwall)
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
target="${1:-build/release}"
if [[ -d "$target" ]]; then
  pitwall="$target/cli/pitwall"
else
  pitwall="$target"
fi
[[ "$pitwall" = /* ]] || pitwall="$PWD/$pitwall"
if [[ ! -x "$pitwall" ]]; then
  echo "derive-builtin-tracks: no pitwall binary at $pitwall (build it, or pass BUILD_DIR)" >&2
  exit 2
fi

# Paths are given relative to the repository, so that derived_from.line_file reads the same
# whoever runs this.
cd "$repo"
lines=../shared/tracks/racelines
if [[ ! -f "$lines/Sakhir.csv" || ! -f "$lines/Spa.csv" ]]; then
  echo "derive-builtin-tracks: public racing lines not found in $repo/$lines" >&2
  exit 2
fi
mkdir -p data/tracks

# Bahrain (Sakhir): pit entry 12 m after the end of Turn 15, pit exit at the end of Turn 1
# (estimated from the line's geometry, docs/tracks.md).
"$pitwall" track derive "$lines/Sakhir.csv" --name bahrain \
  --pit-entry-m 5010 --pit-exit-m 790 --out data/tracks/bahrain.json

# Spa-Francorchamps: pit entry 6813 m, pit exit 490 m (TUMFTM/laptime-simulation track_pars.ini
# for this very line; checked against the geometry in docs/tracks.md).
"$pitwall" track derive "$lines/Spa.csv" --name spa \
  --pit-entry-m 6813 --pit-exit-m 490 --out data/tracks/spa.json
