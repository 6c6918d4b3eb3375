#!/usr/bin/env bash
# Identifies the default car, data/cars/f1-2021.json, from the fastest lap of the 2021 Bahrain race
# (../shared/telemetry/bahrain-2021-race-lap56.csv) on the public Sakhir racing line: the public
# figures of f1-2021-public with the envelope and drag fitted by `pitwall car fit`, at the lap's
# documented conditions (docs/car-fit.md, "The default car"). Writes the car, with its provenance,
# and the fit's plots (docs/img/car-fit-bahrain-2021*.svg); about 30 s on 2 cores. After a refit,
# rebuild the shipped maps (scripts/build-default-maps.sh) and regenerate the validation pages.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
pitwall="${PITWALL:-$root/build/release/cli/pitwall}"
shared="${PITWALL_SHARED_DIR:-$root/../shared}"
# The last lap of the race: the 752 kg minimum mass plus the ~2 kg of fuel left on average over
# it; a final-lap push that runs the store from full (4 MJ) down by 3.5 MJ, within the 4 MJ
# store-to-MGU-K and 2 MJ MGU-K-to-store limits of a lap; fuel free (the flow limit only).
# c2 and d2 stay at the public figures: with them free the lap cannot tell the v and v^2 terms
# apart (standard errors above 100 % of the values), with them held every fitted value is
# determined to 3-80 % (docs/car-fit.md).
OPENBLAS_NUM_THREADS=1 "$pitwall" car fit \
  --telemetry "$shared/telemetry/bahrain-2021-race-lap56.csv" \
  --track "$shared/tracks/racelines/Sakhir.csv" \
  --car f1-2021-public --regulations f1-2014-2021 \
  --mass-kg 754 --battery-mj -3.5 --battery-init-mj 4 \
  --fit c1,c3,d1_traction,d3_traction,d1_braking,d3_braking,cd0 \
  --name f1-2021 --out "$root/data/cars/f1-2021.json" \
  --plot "$root/docs/img/car-fit-bahrain-2021.svg" "$@"
