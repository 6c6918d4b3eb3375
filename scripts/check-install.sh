#!/usr/bin/env bash
# Checks the installed tree (docs/building.md, "Installing"): installs BUILD_DIR (default
# build/release) into a scratch prefix, moves the tree elsewhere (it must not depend on where it
# was installed, nor on the checkout), and runs the installed binary from an unrelated folder with
# no PITWALL_* setting: it must find the built-in data, the dashboard and openapi.yaml on its own.
# Fails too when a path of the checkout is compiled into the binary.
#   scripts/check-install.sh [BUILD_DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$(cd "${1:-$root/build/release}" && pwd)"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
fail() {
  echo "check-install: FAILED: $*" >&2
  exit 1
}

cmake --install "$build" --prefix "$scratch/first" >"$scratch/install.log" ||
  fail "cmake --install $build ($(tail -n 3 "$scratch/install.log"))"
mv "$scratch/first" "$scratch/moved"
prefix="$scratch/moved"
pitwall="$prefix/bin/pitwall"
[[ -x "$pitwall" ]] || fail "no $pitwall"
for f in share/pitwall/data/cars/f1-2021.json share/pitwall/data/maps/bahrain-default.json \
  share/pitwall/openapi.yaml share/pitwall/server/dashboard/index.html; do
  [[ -f "$prefix/$f" ]] || fail "the install has no $f"
done
if strings "$pitwall" | grep -F "$root" >/dev/null; then
  fail "$pitwall holds paths of the checkout: $(strings "$pitwall" | grep -F "$root" | head -n 3 | tr '\n' ' ')"
fi

mkdir -p "$scratch/elsewhere"
cd "$scratch/elsewhere"
run() {  # command... : runs the installed pitwall with no PITWALL_* variable and no checkout
  env -u PITWALL_DATA_DIR -u PITWALL_SHARED_DIR -u PITWALL_DASHBOARD_DIR \
    PITWALL_CACHE_DIR="$scratch/cache" OPENBLAS_NUM_THREADS=1 "$pitwall" "$@"
}
run lap --track bahrain --format json >"$scratch/lap.json" 2>"$scratch/lap.err" ||
  fail "pitwall lap --track bahrain (built-in car, rules and track): $(cat "$scratch/lap.err")"
run plan --track bahrain --laps 57 --format json >"$scratch/plan.json" 2>"$scratch/plan.err" ||
  fail "pitwall plan --track bahrain --laps 57 (built-in map): $(cat "$scratch/plan.err")"
/usr/bin/python3 - "$scratch/lap.json" "$scratch/plan.json" <<'PY' ||
import json, sys
for path, key in zip(sys.argv[1:], ("lap_time_s", "race_time_s")):
    text = json.dumps(json.load(open(path)))
    assert f'"{key}"' in text, f"{path}: no {key}: {text[:200]}"
PY
  fail "pitwall lap/plan: no lap time or race time in their answers"
echo "check-install: the tree installed from $build runs from elsewhere (moved, no settings)"
