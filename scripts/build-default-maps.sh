#!/usr/bin/env bash
# Builds and fits the lap-time maps shipped in data/maps/: for the Bahrain track, the maps of the
# default car and rules (f1-2021 under f1-2014-2021) and of the 2026 car and rules (f1-2026
# under f1-2026), each on its rules' grids (data/regulations/*.json "map_grids"): a normal-lap
# map on the era's dense grid (2200 and 2643 points), in-lap and out-lap maps on its sparse pit
# grid (291 and 421 points each) and, for 2026, a map of laps with Overtake on the dense grid;
# for Spa, the default car's three maps on Spa's own grids (docs/maps.md, "Maps for another
# track"). The track is the map file's name up to its first '-'. Each build solves in worker processes, stores every point in SQLite as it finishes, and resumes
# where it stopped (Ctrl-C and run again); a map that exists is not rebuilt. About 26 min on 2
# cores with the fits (docs/benchmarks.md, "Map build"). Arguments go to every `pitwall map build` (e.g. --jobs 4).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
pitwall="${PITWALL:-$root/build/release/cli/pitwall}"
export OPENBLAS_NUM_THREADS=1  # MUMPS with a threaded BLAS is slower here (docs/lap-solver.md)

build_and_fit() {  # car, regulations, variant, file name, build flags...
  local car="$1" rules="$2" variant="$3" name="$4"
  local track="${name%%-*}"
  local inputs=(--track "$track" --car "$car" --regulations "$rules" --variant "$variant")
  if "$pitwall" map show "${inputs[@]}" >/dev/null 2>&1; then
    echo "build-default-maps: the $car $variant map exists (pitwall map show ${inputs[*]})"
    return
  fi
  "$pitwall" map build "${inputs[@]}" "${@:5}"
  "$pitwall" map fit "${inputs[@]}" --out-dir "$root/data/maps" --name "$name"
}
for variant in nominal in-lap out-lap; do
  suffix="${variant/nominal/default}"
  build_and_fit f1-2021 f1-2014-2021 "$variant" "bahrain-$suffix" "$@"
  build_and_fit f1-2026 f1-2026 "$variant" "bahrain-2026-$suffix" "$@"
done
# Spa, the second built-in track, for the default car and rules, on its own grids
# (data/grids/spa-default.json and spa-pit.json: dense where its 108.6 MJ laps and their kink lie).
for variant in nominal in-lap out-lap; do
  build_and_fit f1-2021 f1-2014-2021 "$variant" "spa-${variant/nominal/default}" "$@"
done
# Laps with Overtake (2026 only: the 2014-21 rules have no Overtake curve).
build_and_fit f1-2026 f1-2026 overtake bahrain-2026-overtake "$@"
"$pitwall" map show --track bahrain
"$pitwall" map show --track bahrain --car f1-2026 --regulations f1-2026
"$pitwall" map show --track spa
