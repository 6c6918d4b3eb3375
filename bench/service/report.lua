-- wrk script shared by bench/service/wrk.sh: an optional request body (WRK_BODY_FILE; POST with
-- Content-Type: application/json) and, with WRK_VARY_FUEL set, a different fuel_mj per request
-- so that each lap request is a real solve rather than a cache hit. At the end it prints one
-- line "RESULT <label> rps=.. p50_ms=.. p90_ms=.. p99_ms=.. max_ms=.. requests=.. errors=..
-- non2xx=.." that wrk.sh collects into its table. (Per-thread counters are not needed: wrk's
-- summary counts every response, and its status counter counts those outside 2xx/3xx.)
local body = nil
local path_ = os.getenv("WRK_PATH") or "/"
local label = os.getenv("WRK_LABEL") or path_
local vary = os.getenv("WRK_VARY_FUEL") ~= nil

local file = os.getenv("WRK_BODY_FILE")
if file ~= nil and file ~= "" then
  local f = assert(io.open(file, "rb"))
  body = f:read("*a")
  f:close()
end

local counter = 0

function setup(thread)
  thread:set("id", math.random(1, 1000000))
end

if body ~= nil and vary then
  request = function()
    counter = counter + 1
    -- 70.000 .. 95.000 MJ in 1 kJ steps: distinct requests, all feasible laps.
    local fuel = 70.0 + ((id * 7919 + counter * 104729) % 25000) / 1000.0
    local b = string.gsub(body, '"fuel_mj"%s*:%s*[-0-9.eE+]+', string.format('"fuel_mj": %.3f', fuel))
    return wrk.format("POST", path_, {["Content-Type"] = "application/json"}, b)
  end
elseif body ~= nil then
  -- One fixed request: let wrk build it once.
  wrk.method = "POST"
  wrk.body = body
  wrk.headers["Content-Type"] = "application/json"
end

done = function(summary, latency, requests)
  local secs = summary.duration / 1e6
  local errors = summary.errors.connect + summary.errors.read + summary.errors.write +
                 summary.errors.timeout
  io.write(string.format(
      "RESULT %s rps=%.1f p50_ms=%.2f p90_ms=%.2f p99_ms=%.2f max_ms=%.2f requests=%d errors=%d non2xx=%d\n",
      label, summary.requests / secs, latency:percentile(50) / 1e3, latency:percentile(90) / 1e3,
      latency:percentile(99) / 1e3, latency.max / 1e3, summary.requests, errors,
      summary.errors.status))
end
