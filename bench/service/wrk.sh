#!/usr/bin/env bash
# Load benchmark of `pitwall serve` with wrk (Debian package `wrk`), over loopback
# (docs/benchmarks.md "Service"). Measures requests/s and latency percentiles of
#   GET  /healthz                      (the HTTP stack alone)
#   GET  /v1/tracks                    (a catalog read)
#   POST /v1/plans, the same body      (the cached path: hash the request, answer the stored
#                                       plan's bytes kept in memory, server/response_cache.hpp)
#                   at 1, 8 and 32 connections (goal: >= 200 req/s, p99 <= 50 ms at 32)
#   POST /v1/laps, a new fuel_mj each  (real lap solves in the solver workers, few connections)
# and the server's resident memory before and after the 60 s plan run at 32 connections. The
# 32-connection plan run is repeated with "Connection: close" (a connection per request).
#
# Usage:
#   bench/service/wrk.sh --pitwall build/release/cli/pitwall \
#       --synthetic-map build/release/tests/openapi_synthetic_map     # starts its own server
#   bench/service/wrk.sh --url http://127.0.0.1:8080                  # a running server
# Options: --duration S (each short run, default 15), --plan-duration S (the 32-connection plan
# run, default 60), --lap-duration S (default 30), --lap-connections N (default 2),
# --workers N (own server's solver workers, default 2), --threads N (wrk threads, default 2),
# --token T (bearer token for the POSTs).
# A server started here gets a fresh database and synthetic lap-time maps (the plans need a map;
# building a real one takes minutes), the same ones the API conformance test uses; with --url the
# server must already have a Bahrain map for f1-2021 / f1-2014-2021 (e.g. `pitwall map build`).
# Output: one line per run, then a Markdown table for docs/benchmarks.md.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
pitwall="" synthetic="" url="" token=""
duration=15 plan_duration=60 lap_duration=30 lap_connections=2 workers=2 threads=2
while [ $# -gt 0 ]; do
  case "$1" in
    --pitwall) pitwall="$2"; shift 2 ;;
    --synthetic-map) synthetic="$2"; shift 2 ;;
    --url) url="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;;
    --plan-duration) plan_duration="$2"; shift 2 ;;
    --lap-duration) lap_duration="$2"; shift 2 ;;
    --lap-connections) lap_connections="$2"; shift 2 ;;
    --workers) workers="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --token) token="$2"; shift 2 ;;
    -h|--help) sed -n '2,24p' "$0"; exit 0 ;;
    *) echo "wrk.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
command -v wrk >/dev/null || { echo "wrk.sh: needs wrk (apt-get install wrk)" >&2; exit 2; }
command -v curl >/dev/null || { echo "wrk.sh: needs curl" >&2; exit 2; }

tmp="$(mktemp -d /tmp/pitwall-wrk.XXXXXX)"
server_pid=""
cleanup() {
  if [ -n "$server_pid" ]; then
    kill -TERM "$server_pid" 2>/dev/null || true
    wait "$server_pid" 2>/dev/null || true
  fi
  rm -rf "$tmp"
}
trap cleanup EXIT

if [ -z "$url" ]; then
  [ -n "$pitwall" ] || { echo "wrk.sh: give --pitwall BIN (own server) or --url URL" >&2; exit 2; }
  mkdir -p "$tmp/cache/maps"
  if [ -n "$synthetic" ]; then
    "$synthetic" "$tmp/cache/maps" >/dev/null
  fi
  port="$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')"
  url="http://127.0.0.1:$port"
  PITWALL_CACHE_DIR="$tmp/cache" OPENBLAS_NUM_THREADS=1 "$pitwall" serve --host 127.0.0.1 \
    --port "$port" --db "$tmp/pitwall.db" --workers "$workers" >"$tmp/server.log" 2>&1 &
  server_pid=$!
  for _ in $(seq 1 200); do
    curl -fsS "$url/readyz" >/dev/null 2>&1 && break
    sleep 0.1
  done
  curl -fsS "$url/readyz" >/dev/null || { echo "wrk.sh: server not ready" >&2; cat "$tmp/server.log" >&2; exit 1; }
fi

auth=()
[ -n "$token" ] && auth=(-H "Authorization: Bearer $token")

# Resident memory (kB) of the server process and of it with its worker processes.
rss_kb() {
  [ -n "$server_pid" ] || { echo "n/a"; return; }
  local self total=0 pid
  self="$(awk '/^VmRSS/ {print $2}' "/proc/$server_pid/status")"
  for pid in $server_pid $(pgrep -P "$server_pid" || true); do
    total=$((total + $(awk '/^VmRSS/ {print $2}' "/proc/$pid/status" 2>/dev/null || echo 0)))
  done
  echo "$self kB (with workers $total kB)"
}

results="$tmp/results.txt"
: >"$results"
# run LABEL CONNECTIONS SECONDS PATH [BODY_FILE [vary]] [TIMEOUT] [EXTRA HEADER]
run() {
  local label="$1" conns="$2" secs="$3" path="$4" body="${5:-}" vary="${6:-}" timeout="${7:-10s}"
  local extra="${8:-}"
  local t=$threads
  [ "$conns" -lt "$t" ] && t=$conns
  local headers=()
  [ -n "$token" ] && headers=(-H "Authorization: Bearer $token")
  [ -n "$extra" ] && headers+=(-H "$extra")
  env WRK_PATH="$path" WRK_LABEL="$label" WRK_BODY_FILE="$body" ${vary:+WRK_VARY_FUEL=1} \
    wrk -t "$t" -c "$conns" -d "${secs}s" --timeout "$timeout" "${headers[@]}" \
    -s "$here/report.lua" "$url$path" | grep '^RESULT' | tee -a "$results"
}

echo "# pitwall service benchmark: $url, $(nproc) cores ($(lscpu | sed -n 's/^Model name: *//p'))"
echo "# server memory at start: $(rss_kb)"

printf '{"track": "bahrain", "laps": 57}' >"$tmp/plan.json"
printf '{"track": "bahrain", "step_m": 10, "samples": 50, "fuel_mj": 80.0}' >"$tmp/lap.json"
# The first plan is computed (201) and stored; every request after it is the cached path.
code="$(curl -sS -o "$tmp/plan-answer.json" -w '%{http_code}' "${auth[@]}" \
  -H 'Content-Type: application/json' --data-binary @"$tmp/plan.json" "$url/v1/plans")"
case "$code" in
  200|201) ;;
  *) echo "wrk.sh: POST /v1/plans answered $code: $(head -c 400 "$tmp/plan-answer.json")" >&2; exit 1 ;;
esac

run "GET /healthz c=8" 8 "$duration" /healthz
run "GET /v1/tracks c=8" 8 "$duration" /v1/tracks
run "POST /v1/plans cached c=1" 1 "$duration" /v1/plans "$tmp/plan.json"
run "POST /v1/plans cached c=8" 8 "$duration" /v1/plans "$tmp/plan.json"
mem_before="$(rss_kb)"
run "POST /v1/plans cached c=32" 32 "$plan_duration" /v1/plans "$tmp/plan.json"
mem_after="$(rss_kb)"
# The same without keep-alive (a new connection per request): tells the server's own cost from
# that of the connection handling (e.g. Nagle's algorithm against delayed ACKs on keep-alive).
run "POST /v1/plans cached c=32 Connection: close" 32 "$duration" /v1/plans "$tmp/plan.json" "" \
  10s "Connection: close"
run "POST /v1/laps solve c=$lap_connections" "$lap_connections" "$lap_duration" /v1/laps \
  "$tmp/lap.json" vary 150s

# The cached runs must have been answered from memory: hits ~ all plan requests, misses ~ 0.
echo "# server response cache: $(curl -fsS "$url/metrics" | sed -n 's/^pitwall_response_cache_\([a-z_]*\) \(.*\)$/\1=\2/p' | tr '\n' ' ')"
echo "# server memory before the ${plan_duration} s plan run at 32 connections: $mem_before"
echo "# server memory after it: $mem_after"
echo
echo "| run | requests/s | p50 ms | p90 ms | p99 ms | max ms | requests | errors | non-2xx |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|"
sed -E 's/^RESULT (.*) rps=([^ ]*) p50_ms=([^ ]*) p90_ms=([^ ]*) p99_ms=([^ ]*) max_ms=([^ ]*) requests=([^ ]*) errors=([^ ]*) non2xx=([^ ]*)$/| \1 | \2 | \3 | \4 | \5 | \6 | \7 | \8 | \9 |/' "$results"
