#!/usr/bin/env bash
# Builds and fits the lap-time maps shipped in data/maps/: the Bahrain map of the
# default car and rules on the default grid (2200 points), and its in-lap and out-lap maps on the
# sparse pit grid (291 points each). Each build solves in worker processes, stores every point
# in SQLite as it finishes, and resumes where it stopped (Ctrl-C and run again); a map that
# exists is not rebuilt. About 6 min on 2 cores with the fits (docs/benchmarks.md, "Map
# build"). Arguments go to every `pitwall map build` (e.g. --jobs 4).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
pitwall="${PITWALL:-$root/build/release/cli/pitwall}"
export OPENBLAS_NUM_THREADS=1  # MUMPS with a threaded BLAS is slower here (docs/lap-solver.md)

build_and_fit() {  # variant, file name, build flags...
  local variant="$1" name="$2"
  if "$pitwall" map show --track bahrain --variant "$variant" >/dev/null 2>&1; then
    echo "build-default-maps: the $variant map exists (pitwall map show --track bahrain --variant $variant)"
    return
  fi
  "$pitwall" map build --track bahrain --variant "$variant" "${@:3}"
  "$pitwall" map fit --track bahrain --variant "$variant" --out-dir "$root/data/maps" --name "$name"
}
build_and_fit nominal bahrain-default "$@"
build_and_fit in-lap bahrain-in-lap "$@"
build_and_fit out-lap bahrain-out-lap "$@"
"$pitwall" map show --track bahrain
