#!/usr/bin/env bash
# Identifies the 2026 car, data/cars/f1-2026.json, from the fastest lap of the first 2026 Sakhir
# test (../shared/telemetry/sakhir-2026-test-fastest-lap.csv) on the public Sakhir racing line
# with the built-in Bahrain track's Straight-Mode zones: the figures of f1-2026-derived with the
# envelope and drag fitted by `pitwall car fit` (docs/model.md, "The 2026 car"). About 2 minutes
# on 2 cores.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
pitwall="${PITWALL:-$root/build/release/cli/pitwall}"
shared="${PITWALL_SHARED_DIR:-$root/../shared}"
# A low-fuel test run: the 768 kg minimum plus 10 kg of fuel; a flying lap from a full store
# run down by the whole 4 MJ window (C5.2.9), recharge within 8.5 MJ (C5.2.10); Overtake off
# (the race deploy curve C5.2.8(i)); fuel free (the 3000 MJ/h flow limit only). c2 and d2 stay
# at the start car's values, as for the default car (docs/car-fit.md).
OPENBLAS_NUM_THREADS=1 "$pitwall" car fit \
  --telemetry "$shared/telemetry/sakhir-2026-test-fastest-lap.csv" \
  --track "$shared/tracks/racelines/Sakhir.csv" --straight-mode-zones bahrain \
  --car f1-2026-derived --regulations f1-2026 \
  --mass-kg 778 --battery-mj -4 --battery-init-mj 4 \
  --fit c1,c3,d1_traction,d3_traction,d1_braking,d3_braking,cd0 \
  --name f1-2026 --out "$root/data/cars/f1-2026.json" \
  --plot "$root/docs/img/car-fit-sakhir-2026.svg" "$@"
