#!/usr/bin/env bash
# Installs every Debian package Pitwall's build, tests and benchmarks need. Idempotent:
# a second run installs nothing. The Dockerfile runs this same script.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  coinor-libipopt-dev libmumps-seq-dev libopenblas0-serial
  libeigen3-dev libceres-dev libcpp-httplib-dev nlohmann-json3-dev libsqlite3-dev sqlite3 libssl-dev
  libfmt-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  clang-format clang-tidy
  # scripts/test-hardened.sh: clang with its sanitizer runtimes and libFuzzer (the runtimes are
  # only recommended by clang), and llvm-symbolizer for readable sanitizer reports.
  clang libclang-rt-14-dev libfuzzer-14-dev llvm
  python3-jsonschema python3-yaml wrk curl chromium
  # clients/python's tests (ctest python_client): pytest, and pandas (to_dataframe() is tested,
  # never skipped).
  python3-pytest python3-pandas
)
missing=()
# Node.js with npm runs the dashboard's end-to-end test and installs its plotting library. Take
# Debian's only when the machine has none (a NodeSource nodejs already carries npm and would
# conflict with Debian's npm package).
command -v npm >/dev/null 2>&1 || packages+=(nodejs npm)
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  "$(dirname "$0")/install-dashboard.sh"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
# The dashboard's plotting library (served by `pitwall serve`) and its test's npm packages.
"$(dirname "$0")/install-dashboard.sh"
