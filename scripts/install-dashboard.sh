#!/usr/bin/env bash
# Installs the project's npm packages exactly as tests/dashboard/package-lock.json pins them, in
# one `npm ci` (uPlot; playwright-core for the dashboard's end-to-end test, which downloads no
# browser; @redocly/cli and @stoplight/spectral-cli, which lint openapi.yaml in ctest
# openapi_redocly and openapi_spectral) and
# copies the plotting library into server/dashboard/vendor/, where `pitwall serve` serves it:
# the dashboard loads nothing from a CDN. Then the deployment check's packages, as
# tests/deploy/package-lock.json pins them. Debian's chromium, which the end-to-end test drives,
# is a Debian package (scripts/install-deps.sh). Idempotent; needs node and npm.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
tests="$root/tests/dashboard"
vendor="$root/server/dashboard/vendor"

if ! command -v npm >/dev/null 2>&1; then
  echo "install-dashboard: npm is missing (Debian package npm)" >&2
  exit 1
fi
# npm ci: exactly the lock file's versions; no browser download (playwright-core has none).
# --prefer-offline: packages already in npm's cache (the lock file pins their integrity) are not
# revalidated against the registry, which halves a repeated install.
(cd "$tests" && npm ci --prefer-offline --no-audit --no-fund --loglevel=error)

mkdir -p "$vendor"
for f in uPlot.esm.js uPlot.min.css; do
  install -m 0644 "$tests/node_modules/uplot/dist/$f" "$vendor/$f"
done
install -m 0644 "$tests/node_modules/uplot/LICENSE" "$vendor/uPlot.LICENSE"
echo "install-dashboard: uPlot $(node -p "require('$tests/node_modules/uplot/package.json').version") in $vendor"

# The deployment check's packages (tests/deploy/k8s.mjs: the Kubernetes schemas and a YAML
# reader), as tests/deploy/package-lock.json pins them. The image's build stage runs this script
# before the rest of the checkout is copied in (docker/Dockerfile), and needs none of them.
deploy="$root/tests/deploy"
if [ -f "$deploy/package-lock.json" ]; then
  (cd "$deploy" && npm ci --no-audit --no-fund --loglevel=error)
  echo "install-dashboard: kubernetes-models $(node -p "require('$deploy/node_modules/kubernetes-models/package.json').version") in $deploy"
fi
