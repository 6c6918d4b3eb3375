openapi: 3.1.0
jsonSchemaDialect: https://json-schema.org/draft/2020-12/schema
info:
  title: Pitwall strategy service
  version: 0.7.0
  license: {name: MIT, identifier: MIT}
  summary: Minimum-race-time energy allocation for the hybrid-electric F1 power unit, as a service.
  description: |
    The REST/JSON API of `pitwall serve`. It calls the same use cases as the
    `pitwall` CLI: a result document here is the document `pitwall ... --format json` prints,
    wrapped in a stored-object envelope. The physics is Duhr et al., "Minimum-Race-Time Energy
    Allocation Strategies for the Hybrid-Electric F1 Power Unit", IEEE TVT 2023.

    Conventions
    - This document's version is the software's: `GET /healthz` and `pitwall --version` say
      which one a server runs.
    - Field names carry their units: `fuel_mj`, `mass_kg`, `lap_time_s`, `step_m`, `v_mps`.
      Summaries use MJ, kW and km/h; per-node trajectories are SI (J, W, m/s).
    - Request bodies are strict: an unknown member, a wrong type or a value outside its range is
      a 400 `invalid-field` problem naming the JSON pointer of each bad field and the limit it
      broke. The ranges below (minimum / maximum) are the ones the server enforces.
    - Every stored object carries the hash of the inputs it was computed from (`inputs_hash`);
      an equal request answers the stored object (200) instead of computing again, so responses
      are deterministic for equal inputs.
    - Every error is `application/problem+json` (RFC 9457). No user input produces a 500.
    - Bodies need `Content-Type: application/json` and a `Content-Length`. Chunked bodies
      (`Transfer-Encoding`) are refused with 411 and bodies above 8 MiB with 413, before they
      are read. A request with neither header has no body (RFC 9112 §6.3): `curl -X POST
      .../cancel` works; an operation that needs a body answers 400 `malformed-json`.
    - Results never show the server's file paths: maps are named by `map_id`, stored tracks,
      cars and regulation sets by their id.
    - With a bearer token configured (`pitwall serve --token`, `PITWALL_TOKEN`), every write
      (POST) needs `Authorization: Bearer <token>`; reads stay open.
    - Computations run in solver worker processes behind a bounded queue; when it is full the
      server answers 503 `overloaded` with `Retry-After`.
    - `Host` must name the server (against DNS rebinding; the port is ignored). Bound to a
      loopback address (the default) it answers `localhost`, `127.0.0.1`, `[::1]` and the bound
      address; bound to another address, that address and the loopback names; bound to
      `0.0.0.0` or `::`, any name. `--allowed-host` (`PITWALL_ALLOWED_HOSTS`) names more, `*`
      any. Another name is 421 `host-not-allowed` (`errors[0].field` is `Host`), an HTTP/1.1
      request without exactly one `Host` of the form host[:port] is 400; both close the
      connection and the value is never repeated. Answered before any operation, so no
      operation lists 421.
    - A path asked with a method it does not have is 405 `method-not-allowed` with `Allow`
      listing the methods it has (e.g. `GET, HEAD, POST, OPTIONS`); `OPTIONS` on any path below
      is 204 with `Allow` and runs nothing.
      `HEAD` is answered wherever `GET` is. Neither appears as an operation below.
    - Cross-origin (CORS): none unless origins are named with `--cors-origin`
      (`PITWALL_CORS_ORIGINS`), matched exactly. Their requests get
      `Access-Control-Allow-Origin: <origin>`, `Vary: Origin` and
      `Access-Control-Expose-Headers` (X-Request-Id, Location, Retry-After, X-Pitwall-Cache,
      WWW-Authenticate, Content-Range, Content-Disposition); their preflight (`OPTIONS` with
      `Access-Control-Request-Method`) is 204 with `Access-Control-Allow-Methods` (the path's),
      `-Allow-Headers: Authorization, Content-Type, X-Request-Id` and `-Max-Age: 600`. An
      `OPTIONS` or a write whose `Origin` is neither named nor the server's own is 403
      `origin-not-allowed`, and the connection closes (before any operation, so none lists
      403); reads from such origins get no CORS headers.
      The bearer token is still needed for writes; an `OPTIONS` never stands in for one.
    - A write the server cannot store (the database refuses writes, the stored files' folder
      cannot be written, the disk is full) is 503 `storage-unavailable` with `Retry-After`;
      `/readyz` then says which check failed.
    - Stored names (`name` of a stored track, car, regulation set, inline grid or fitted car)
      are 1-64 characters of `[a-z0-9._-]`, as built-in names are (400 naming `/name`). A track,
      car, regulation set or grid is kept as a file of at most 2 MiB (`--max-stored-file-bytes`),
      checked before it is written (413 naming the member and the limit).
    - Connections are bounded before any operation sees them (docs/service.md, Connections):
      more than `--max-connections` open → 503 `too-many-connections`, more than
      `--max-client-connections` from one address → 429 `too-many-connections`, a request
      whose headers and body do not all arrive within `--request-timeout-s` (10 s) → 408
      `request-timeout`; each of these answers closes its connection.
    - An error lists at most 20 field problems in `errors`, and their count in `errors_total`
      when there were more.
servers:
  - url: http://127.0.0.1:8080
    description: "`pitwall serve` with its defaults (loopback, port 8080)"
tags:
  - name: ops
    description: Liveness, readiness, metrics and this document (not versioned).
  - name: catalog
    description: Tracks, cars and regulation sets, built-in and stored.
  - name: laps
    description: Single-lap minimum-lap-time solves (paper §IV, Problem 2).
  - name: maps
    description: Lap-time maps (paper §V) built from grids of lap solves.
  - name: race
    description: Race plans, fuel-load sweeps, MPC sessions (paper §VI-VII).
  - name: batches
    description: Many plan or sweep requests in one call.
  - name: jobs
    description: Durable background jobs (map builds, post-evaluations, batches, car fits).
  - name: cars
    description: Car identification from measured laps (FastF1 telemetry), docs/car-fit.md.

security:
  - {}
  - bearerAuth: []

paths:
  /healthz:
    get:
      operationId: getHealth
      tags: [ops]
      summary: Liveness (the process is up)
      security: []
      responses:
        "200":
          description: The process is alive.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Health"}
              example: {status: ok, version: 0.7.0}
        "400": {$ref: "#/components/responses/BadRequest"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
  /readyz:
    get:
      operationId: getReadiness
      tags: [ops]
      summary: Readiness (database open and writable, files writable, workers up, queue not full)
      description: |
        Every check is cheap: a write transaction begun and rolled back (waiting at most 1 s
        for another process's lock) and one small file made and removed in the stored files'
        folder. `failed` names the checks that failed; no answer names a file.
      security: []
      responses:
        "200":
          description: Ready to take requests.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Readiness"}
              example: {status: ready, failed: [], database: true, database_writable: true,
                        files_writable: true, workers: 2, queue_depth: 0, queue_running: 0,
                        queue_capacity: 16, accepting: true}
        "503":
          description: |
            Not ready (starting, shutting down, the queue is full, or storage cannot be written:
            `failed` says which), with `Retry-After`.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Readiness"}
            application/problem+json:
              schema: {$ref: "#/components/schemas/Problem"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
  /metrics:
    get:
      operationId: getMetrics
      tags: [ops]
      summary: Prometheus metrics
      description: |
        Prometheus text format 0.0.4: `pitwall_http_requests_total{route,status}`,
        `pitwall_http_request_duration_seconds` (histogram by route), `pitwall_jobs{state}`,
        `pitwall_solver_seconds_total`, `pitwall_queue_depth`.
      security: []
      responses:
        "200":
          description: The metrics.
          content:
            text/plain:
              schema: {type: string}
              example: |
                # TYPE pitwall_http_requests_total counter
                pitwall_http_requests_total{route="/v1/plans",status="201"} 1
        "400": {$ref: "#/components/responses/BadRequest"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
  /openapi.yaml:
    get:
      operationId: getOpenApi
      tags: [ops]
      summary: This document
      security: []
      responses:
        "200":
          description: The OpenAPI document the server implements.
          content:
            application/yaml:
              schema: {type: string}
        "206":
          description: |
            One byte range of the document (`Range: bytes=first-last`, with `Content-Range`).
            Static files honour at most one range; API and error answers ignore `Range`.
          content:
            application/yaml:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
  /:
    get:
      operationId: getDashboard
      tags: [ops]
      summary: The web dashboard (static files)
      security: []
      responses:
        "200":
          description: The dashboard's start page.
          content:
            text/html:
              schema: {type: string}
        "206":
          description: One byte range of the page (`Range`, as for /openapi.yaml).
          content:
            text/html:
              schema: {type: string}
        "304":
          description: "`If-None-Match` named the page's `ETag`: unchanged, no body."
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}

  # ---------------------------------------------------------------------------------------
  /v1/tracks:
    get:
      operationId: listTracks
      tags: [catalog]
      summary: List tracks (built-in and stored)
      responses:
        "200":
          description: Every track, built-ins first.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/TrackList"}
              example:
                items:
                  - {id: bahrain, name: bahrain, builtin: true, length_m: 5355.429, source: built-in}
                  - {id: spa, name: spa, builtin: true, length_m: 6938.252, source: built-in}
        "400": {$ref: "#/components/responses/BadRequest"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
    post:
      operationId: createTrack
      tags: [catalog]
      summary: Store a track from a racing-line CSV or a segment description
      description: |
        The track is validated exactly as a track file is (docs/tracks.md) and answered with
        its summary (`pitwall track show`). Its id is the hash of the request; use it as
        `track` in lap, map and race requests. Storing an equal request again answers 200 with
        the stored track.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/TrackCreate"}
            examples:
              segments:
                summary: An oval from segments
                value:
                  name: oval
                  segments:
                    name: oval
                    segments:
                      - {kind: straight, length_m: 400}
                      - {kind: arc, length_m: 251.327, radius_m: 80, turn: left}
                      - {kind: straight, length_m: 400}
                      - {kind: arc, length_m: 251.327, radius_m: 80, turn: left}
              csv:
                summary: A racing line (TUMFTM racetrack-database format)
                value:
                  name: my-line
                  csv: "# x_m,y_m\n0,0\n5,0\n10,0.2\n..."
      parameters:
        - {$ref: "#/components/parameters/IdempotencyKey"}
      responses:
        "409": {$ref: "#/components/responses/Conflict"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "201":
          description: Stored.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
            Location: {$ref: "#/components/headers/Location"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/TrackObject"}
        "200":
          description: An equal track was stored before; it is answered.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/TrackObject"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/tracks/{id}:
    parameters:
      - {$ref: "#/components/parameters/CatalogId"}
    get:
      operationId: getTrack
      tags: [catalog]
      summary: Get a track (a built-in name or a stored track's id)
      parameters:
        - {$ref: "#/components/parameters/IfNoneMatch"}
      responses:
        "304": {$ref: "#/components/responses/NotModified"}
        "200":
          description: The track and its summary.
          headers:
            ETag: {$ref: "#/components/headers/ETag"}
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/TrackObject"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}

  /v1/cars:
    get:
      operationId: listCars
      tags: [catalog]
      summary: List cars (built-in and stored)
      responses:
        "200":
          description: Every car.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/CatalogList"}
              example:
                items:
                  - {id: f1-2021, name: f1-2021, builtin: true}
                  - {id: f1-2021-public, name: f1-2021-public, builtin: true}
        "400": {$ref: "#/components/responses/BadRequest"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
    post:
      operationId: createCar
      tags: [catalog]
      summary: Store a car (the body is a car file's content)
      description: Validated exactly as data/cars/*.json are; every problem is reported at once.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Car"}
      parameters:
        - {$ref: "#/components/parameters/IdempotencyKey"}
      responses:
        "409": {$ref: "#/components/responses/Conflict"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "201":
          description: Stored.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
            Location: {$ref: "#/components/headers/Location"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/CarObject"}
        "200":
          description: An equal car was stored before.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/CarObject"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/cars/fits:
    post:
      operationId: requestCarFit
      tags: [cars]
      summary: Fit a car's envelope and drag to measured laps (a durable car_fit job)
      description: |
        Identifies the envelope (48)-(50) and drag (17) of a car from one or more measured
        laps (docs/car-fit.md). The telemetry travels inline as the CSV text of a FastF1
        `get_telemetry()` export (at most 4 MiB per lap, 8 laps, within the 8 MiB body limit);
        car, regulations and track are built-in names (a server's files are not the client's).
        The request is checked at once (400 naming the JSON pointer, the CSV line or column
        and the limit); the fit itself runs in a worker process as a `car_fit` job (202), whose
        progress is its refinement iterations (`done` of `total`; GET on the fit shows the
        stage and cost while pending). `"nlp": false` refines on the QSS lap only (seconds
        instead of minutes). A fit that does not converge fails its job (422 solver-failed,
        the reason in the detail) and its object keeps the report, without a car. An equal
        request finds the stored fit (200 when ready, 202 while it runs).
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/CarFitRequest"}
            example: {track: bahrain, car: f1-2021, regulations: f1-2014-2021, nlp: false,
                      laps: [{name: lap56, mass_kg: 760, battery_mj: -2, battery_init_mj: 4,
                              telemetry_csv: "Time,Distance,Speed\n0.0,0.3,293.6\n..."}]}
      parameters:
        - {$ref: "#/components/parameters/IdempotencyKey"}
      responses:
        "409": {$ref: "#/components/responses/Conflict"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "200":
          description: The fit exists (ready).
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/CarFitObject"}
        "202":
          description: The fit is running; follow the job.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
            Location: {$ref: "#/components/headers/Location"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/JobAccepted"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/cars/fits/{id}:
    parameters:
      - {$ref: "#/components/parameters/Id"}
    get:
      operationId: getCarFit
      tags: [cars]
      summary: A car fit's status, progress, or report with the fitted car
      parameters:
        - {$ref: "#/components/parameters/IfNoneMatch"}
      responses:
        "304": {$ref: "#/components/responses/NotModified"}
        "200":
          description: |
            The fit: pending (result {job_id, progress {stage, iteration, cost}}), ready (the
            report with the fitted car and its provenance) or failed (result {job_id, error,
            report}).
          headers:
            ETag: {$ref: "#/components/headers/ETag"}
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/CarFitObject"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
    delete:
      operationId: deleteCarFit
      tags: [cars]
      summary: Delete a car fit
      description: |
        Removes the stored object in one transaction (nothing else is removed); a request
        for the same inputs computes it again. Refused with 409 while a queued or running
        job computes it: cancel the job first.
      security: [{bearerAuth: []}]
      responses:
        "204": {description: Deleted.}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/cars/{id}:
    parameters:
      - {$ref: "#/components/parameters/CatalogId"}
    get:
      operationId: getCar
      tags: [catalog]
      summary: Get a car (a built-in name or a stored car's id)
      parameters:
        - {$ref: "#/components/parameters/IfNoneMatch"}
      responses:
        "304": {$ref: "#/components/responses/NotModified"}
        "200":
          description: The car.
          headers:
            ETag: {$ref: "#/components/headers/ETag"}
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/CarObject"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}

  /v1/regulations:
    get:
      operationId: listRegulations
      tags: [catalog]
      summary: List regulation sets (built-in and stored)
      responses:
        "200":
          description: Every regulation set.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/CatalogList"}
              example:
                items:
                  - {id: f1-2014-2021, name: f1-2014-2021, builtin: true}
                  - {id: f1-2026, name: f1-2026, builtin: true}
        "400": {$ref: "#/components/responses/BadRequest"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
    post:
      operationId: createRegulations
      tags: [catalog]
      summary: Store a regulation set (the body is a regulations file's content)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Regulations"}
      parameters:
        - {$ref: "#/components/parameters/IdempotencyKey"}
      responses:
        "409": {$ref: "#/components/responses/Conflict"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "201":
          description: Stored.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
            Location: {$ref: "#/components/headers/Location"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/RegulationsObject"}
        "200":
          description: An equal regulation set was stored before.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/RegulationsObject"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/regulations/{id}:
    parameters:
      - {$ref: "#/components/parameters/CatalogId"}
    get:
      operationId: getRegulations
      tags: [catalog]
      summary: Get a regulation set (a built-in name or a stored set's id)
      parameters:
        - {$ref: "#/components/parameters/IfNoneMatch"}
      responses:
        "304": {$ref: "#/components/responses/NotModified"}
        "200":
          description: The regulation set.
          headers:
            ETag: {$ref: "#/components/headers/ETag"}
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/RegulationsObject"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}

  # ---------------------------------------------------------------------------------------
  /v1/laps:
    post:
      operationId: solveLap
      tags: [laps]
      summary: Solve one lap (synchronous, with a time limit)
      description: |
        The minimum-lap-time problem (paper Problem 2) at the lap's fuel allocation ΔE_f,
        battery allocation ΔE_b, mass m and initial battery energy E_b,init; omitted ones take
        their nominal values. Runs in a solver worker process, never on the HTTP thread. The
        answer carries the lap time, energies, sensitivities ∂t/∂ΔE_f, ∂t/∂ΔE_b, ∂t/∂m and the
        per-node trajectories, downsampled to `samples` nodes (the stored lap keeps all).
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/LapRequest"}
            examples:
              nominal:
                summary: The nominal Bahrain lap, coarse grid
                value: {track: bahrain, step_m: 10, samples: 100}
              allocation:
                summary: A given allocation
                value: {track: bahrain, fuel_mj: 80, battery_mj: -1, mass_kg: 800,
                        time_limit_s: 60}
              free-fuel:
                summary: The free-fuel lap (only the fuel-flow limit binds), coarse grid
                value: {track: bahrain, fuel_mj: free, step_m: 10, samples: 100}
      parameters:
        - {$ref: "#/components/parameters/IdempotencyKey"}
      responses:
        "409": {$ref: "#/components/responses/Conflict"}
        "201":
          description: Solved and stored.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
            Location: {$ref: "#/components/headers/Location"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/LapObject"}
        "200":
          description: An equal lap was solved before; it is answered without a solve.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/LapObject"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
        "504": {$ref: "#/components/responses/Timeout"}
    get:
      operationId: listLaps
      tags: [laps]
      summary: List stored laps (newest first, without results)
      parameters:
        - {$ref: "#/components/parameters/Cursor"}
        - {$ref: "#/components/parameters/Limit"}
        - {$ref: "#/components/parameters/Offset"}
      responses:
        "200":
          description: A page of laps.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/ObjectPage"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
  /v1/laps/{id}:
    parameters:
      - {$ref: "#/components/parameters/Id"}
    get:
      operationId: getLap
      tags: [laps]
      summary: Get a stored lap
      parameters:
        - {$ref: "#/components/parameters/IfNoneMatch"}
        - {$ref: "#/components/parameters/Samples"}
      responses:
        "304": {$ref: "#/components/responses/NotModified"}
        "200":
          description: The lap.
          headers:
            ETag: {$ref: "#/components/headers/ETag"}
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/LapObject"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}

    delete:
      operationId: deleteLap
      tags: [laps]
      summary: Delete a lap
      description: |
        Removes the stored object in one transaction (nothing else is removed); a request
        for the same inputs computes it again. Refused with 409 while a queued or running
        job computes it: cancel the job first.
      security: [{bearerAuth: []}]
      responses:
        "204": {description: Deleted.}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
  # ---------------------------------------------------------------------------------------
  /v1/maps:
    post:
      operationId: requestMap
      tags: [maps]
      summary: Request a lap-time map (answered at once if it exists, else built by a job)
      description: |
        A map is identified by the hash of its inputs (track samples, car, rules, grid,
        variant, step and solver settings): that hash is its id. An existing map is answered
        with 200; otherwise a `map_build` job solves the grid's laps in worker processes,
        stores every point durably (a restarted server resumes from them) and fits the map.
        With `adaptive` the job is the adaptive build of `pitwall map build --adaptive`
        (docs/maps.md, "Adaptive builds"): the points an adaptive loop chooses in the grid's
        box, solved and stored the same way, fitted, and measured with the grid map of the
        same inputs on a validation grid. Its id is the hash of the inputs without the grid
        and of the adaptive design, not of the target or the budget: a map of that id that
        exists is answered as it is.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/MapRequest"}
            example: {track: bahrain, car: f1-2021, regulations: f1-2014-2021, grid: default,
                      variant: nominal}
      parameters:
        - {$ref: "#/components/parameters/IdempotencyKey"}
      responses:
        "409": {$ref: "#/components/responses/Conflict"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "200":
          description: The map exists.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/MapObject"}
        "202":
          description: The map is being built; follow the job.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
            Location: {$ref: "#/components/headers/Location"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/JobAccepted"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
    get:
      operationId: listMaps
      tags: [maps]
      summary: List maps (ready and being built, without results)
      parameters:
        - {$ref: "#/components/parameters/Cursor"}
        - {$ref: "#/components/parameters/Limit"}
        - {$ref: "#/components/parameters/Offset"}
      responses:
        "200":
          description: A page of maps.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/ObjectPage"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
  /v1/maps/{id}:
    parameters:
      - {$ref: "#/components/parameters/Id"}
    get:
      operationId: getMap
      tags: [maps]
      summary: A map's status, metrics, input ranges and provenance
      parameters:
        - {$ref: "#/components/parameters/IfNoneMatch"}
      responses:
        "304": {$ref: "#/components/responses/NotModified"}
        "200":
          description: The map (status `pending` while its job runs).
          headers:
            ETag: {$ref: "#/components/headers/ETag"}
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/MapObject"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
    delete:
      operationId: deleteMap
      tags: [maps]
      summary: Delete a map
      description: |
        Removes the stored object in one transaction (nothing else is removed); a request
        for the same inputs computes it again. Refused with 409 while a queued or running
        job computes it: cancel the job first. A built-in (shipped) map is 403.
      security: [{bearerAuth: []}]
      responses:
        "204": {description: Deleted.}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/maps/{id}/download:
    parameters:
      - {$ref: "#/components/parameters/Id"}
    get:
      operationId: downloadMap
      tags: [maps]
      summary: The map artifact (the JSON file `pitwall map fit` writes)
      parameters:
        - {$ref: "#/components/parameters/IfNoneMatch"}
      responses:
        "304": {$ref: "#/components/responses/NotModified"}
        "200":
          description: The map artifact, as a download.
          headers:
            ETag: {$ref: "#/components/headers/ETag"}
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
            Content-Disposition:
              schema: {type: string}
              example: attachment; filename="map-0123456789abcdef.json"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/MapArtifact"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
  /v1/maps/{id}/eval:
    parameters:
      - {$ref: "#/components/parameters/Id"}
    post:
      operationId: evaluateMap
      tags: [maps]
      summary: Evaluate a map at points
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/MapEvalRequest"}
            example:
              points:
                - {fuel_mj: 83.8, battery_mj: 0, mass_kg: 807, battery_init_mj: 2}
      responses:
        "200":
          description: The map's lap time at every point.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/MapEvalDocument"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
        "504": {$ref: "#/components/responses/Timeout"}

  # ---------------------------------------------------------------------------------------
  /v1/races/direct:
    post:
      operationId: requestDirectRace
      tags: [race]
      summary: The whole race as one minimum-time problem, against Problem 1 (a durable race_direct job)
      description: |
        Solves every lap of the race in one NLP on the lap solver's model and grid
        (docs/race-direct.md): speed continuous from lap to lap, the race's fuel budget (6) and
        final battery (9) as bounds, the battery's path bounds (40)-(41) everywhere, the per-lap
        MGU-K limits lap by lap, and the mass falling with the fuel burned. Next to it, Problem 1
        on the maps of the same race (its race time on the maps and, with `post_evaluate`, its
        plan re-solved lap by lap with the lap solver), with the per-lap differences (the
        paper's §VI-B and Fig. 11). The request is checked at once (400); the solve runs in a
        worker process as a `race_direct` job (202), whose progress is the outer iterations of
        the mass profile (GET on the solve shows the latest race time while pending). An equal
        request finds the stored solve (200 when ready, 202 while it runs). With `pit_laps`, each
        in-lap and out-lap has the pit-lane speed limit (70)-(71) on its stretch.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/DirectRaceRequest"}
            example: {track: bahrain, laps: 3, fuel_kg: 6, post_evaluate: true}
      parameters:
        - {$ref: "#/components/parameters/IdempotencyKey"}
      responses:
        "409": {$ref: "#/components/responses/Conflict"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "200":
          description: The solve exists (ready).
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/DirectRaceObject"}
        "202":
          description: The solve is running; follow the job.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
            Location: {$ref: "#/components/headers/Location"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/JobAccepted"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/races/direct/{id}:
    parameters:
      - {$ref: "#/components/parameters/Id"}
    get:
      operationId: getDirectRace
      tags: [race]
      summary: A full-race solve's status, progress, or report
      parameters:
        - {$ref: "#/components/parameters/IfNoneMatch"}
      responses:
        "304": {$ref: "#/components/responses/NotModified"}
        "200":
          description: |
            The solve: pending (result {job_id, progress {iteration, race_time_s,
            mass_change_kg, nlp_iterations, wall_time_s}}), ready (the report) or failed
            (result {job_id, error, report}).
          headers:
            ETag: {$ref: "#/components/headers/ETag"}
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/DirectRaceObject"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
    delete:
      operationId: deleteDirectRace
      tags: [race]
      summary: Delete a full-race solve
      description: |
        Removes the stored object in one transaction (nothing else is removed); a request
        for the same inputs computes it again. Refused with 409 while a queued or running
        job computes it: cancel the job first.
      security: [{bearerAuth: []}]
      responses:
        "204": {description: Deleted.}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/plans:
    post:
      operationId: createPlan
      tags: [race]
      summary: Plan a race (optimal allocation and the heuristic, compared)
      description: |
        The race NLP on the lap-time maps (paper §VI) and the heuristic baseline, with their
        per-lap comparison (Fig. 12). Synchronous (201); with `post_evaluate: true` the plan's
        laps are re-solved with the lap solver in a `post_evaluation` job (202) whose
        `result_url` is the plan. A fuel load too small to finish is 422 `infeasible` with the
        least fuel load that finishes in `errors[].limit`.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/PlanRequest"}
            examples:
              nominal:
                summary: Bahrain, 57 laps, the full 110 kg allowance
                value: {track: bahrain, laps: 57}
              pit_stops:
                summary: Two stops and less fuel
                value: {track: bahrain, laps: 57, fuel_kg: 105, pit_laps: [10, 35]}
      parameters:
        - {$ref: "#/components/parameters/IdempotencyKey"}
      responses:
        "409": {$ref: "#/components/responses/Conflict"}
        "201":
          description: Planned and stored.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
            Location: {$ref: "#/components/headers/Location"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/PlanObject"}
        "200":
          description: An equal plan was computed before.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
            X-Pitwall-Cache: {$ref: "#/components/headers/CacheStatus"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/PlanObject"}
        "202":
          description: The plan is being post-evaluated; follow the job.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
            Location: {$ref: "#/components/headers/Location"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/JobAccepted"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
        "504": {$ref: "#/components/responses/Timeout"}
    get:
      operationId: listPlans
      tags: [race]
      summary: List plans (newest first, without results)
      parameters:
        - {$ref: "#/components/parameters/Cursor"}
        - {$ref: "#/components/parameters/Limit"}
        - {$ref: "#/components/parameters/Offset"}
      responses:
        "200":
          description: A page of plans.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/ObjectPage"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
  /v1/plans/{id}:
    parameters:
      - {$ref: "#/components/parameters/Id"}
    get:
      operationId: getPlan
      tags: [race]
      summary: Get a plan
      parameters:
        - {$ref: "#/components/parameters/IfNoneMatch"}
      responses:
        "304": {$ref: "#/components/responses/NotModified"}
        "200":
          description: The plan (status `pending` while a post-evaluation runs).
          headers:
            ETag: {$ref: "#/components/headers/ETag"}
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
            X-Pitwall-Cache: {$ref: "#/components/headers/CacheStatus"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/PlanObject"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}

    delete:
      operationId: deletePlan
      tags: [race]
      summary: Delete a plan
      description: |
        Removes the stored object in one transaction (nothing else is removed); a request
        for the same inputs computes it again. Refused with 409 while a queued or running
        job computes it: cancel the job first.
      security: [{bearerAuth: []}]
      responses:
        "204": {description: Deleted.}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/sweeps:
    post:
      operationId: createSweep
      tags: [race]
      summary: Sweep the race time over the fuel load (Fig. 13)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/SweepRequest"}
            example: {track: bahrain, laps: 57, from_kg: 95, to_kg: 110, points: 16}
      parameters:
        - {$ref: "#/components/parameters/IdempotencyKey"}
      responses:
        "409": {$ref: "#/components/responses/Conflict"}
        "201":
          description: Swept and stored.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
            Location: {$ref: "#/components/headers/Location"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/SweepObject"}
        "200":
          description: An equal sweep was computed before.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
            X-Pitwall-Cache: {$ref: "#/components/headers/CacheStatus"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/SweepObject"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
        "504": {$ref: "#/components/responses/Timeout"}
    get:
      operationId: listSweeps
      tags: [race]
      summary: List sweeps (newest first, without results)
      parameters:
        - {$ref: "#/components/parameters/Cursor"}
        - {$ref: "#/components/parameters/Limit"}
        - {$ref: "#/components/parameters/Offset"}
      responses:
        "200":
          description: A page of sweeps.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/ObjectPage"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
  /v1/sweeps/{id}:
    parameters:
      - {$ref: "#/components/parameters/Id"}
    get:
      operationId: getSweep
      tags: [race]
      summary: Get a sweep
      parameters:
        - {$ref: "#/components/parameters/IfNoneMatch"}
      responses:
        "304": {$ref: "#/components/responses/NotModified"}
        "200":
          description: The sweep.
          headers:
            ETag: {$ref: "#/components/headers/ETag"}
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
            X-Pitwall-Cache: {$ref: "#/components/headers/CacheStatus"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/SweepObject"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}

    delete:
      operationId: deleteSweep
      tags: [race]
      summary: Delete a sweep
      description: |
        Removes the stored object in one transaction (nothing else is removed); a request
        for the same inputs computes it again. Refused with 409 while a queued or running
        job computes it: cancel the job first.
      security: [{bearerAuth: []}]
      responses:
        "204": {description: Deleted.}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/mpc/sessions:
    post:
      operationId: createMpcSession
      tags: [race]
      summary: Start an MPC session from a race definition
      description: |
        The race definition is a plan request (track, laps, fuel load, maps, ...). The answer
        is the session with its initial plan; each lap's measurement is then POSTed to
        `/v1/mpc/sessions/{id}/laps` (paper §VII, the model-predictive controller).
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/MpcSessionRequest"}
            example: {track: bahrain, laps: 57, fuel_kg: 110}
      parameters:
        - {$ref: "#/components/parameters/IdempotencyKey"}
      responses:
        "409": {$ref: "#/components/responses/Conflict"}
        "201":
          description: Started.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
            Location: {$ref: "#/components/headers/Location"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/MpcSessionObject"}
        "200":
          description: An equal session exists.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/MpcSessionObject"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
        "504": {$ref: "#/components/responses/Timeout"}
  /v1/mpc/sessions/{id}:
    parameters:
      - {$ref: "#/components/parameters/Id"}
    get:
      operationId: getMpcSession
      tags: [race]
      summary: A session's definition, laps so far and current plan
      responses:
        "200":
          description: The session.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/MpcSessionObject"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
    delete:
      operationId: deleteMpcSession
      tags: [race]
      summary: Delete an MPC session (with its laps)
      description: |
        Removes the stored object in one transaction (nothing else is removed); a request
        for the same inputs computes it again. Refused with 409 while a queued or running
        job computes it: cancel the job first.
      security: [{bearerAuth: []}]
      responses:
        "204": {description: Deleted.}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/mpc/sessions/{id}/laps:
    parameters:
      - {$ref: "#/components/parameters/Id"}
    post:
      operationId: postMpcLap
      tags: [race]
      summary: One lap's measurement in; that lap's targets and the updated plan out
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/MpcLapRequest"}
            example: {lap: 1, fuel_mj: 83.2, battery_mj: 3.9,
                      events: {pit_stops: [{in_lap: 20}]}}
      responses:
        "200":
          description: |
            The lap's targets and the updated plan (the `pitwall mpc step` document); stored as
            the session's lap `lap` (posting a lap again replaces it).
          content:
            application/json:
              schema: {$ref: "#/components/schemas/MpcStepDocument"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
        "504": {$ref: "#/components/responses/Timeout"}
    get:
      operationId: listMpcLaps
      tags: [race]
      summary: The session's laps so far
      responses:
        "200":
          description: Every lap posted, in lap order.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/MpcLapList"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}

  # ---------------------------------------------------------------------------------------
  /v1/batches:
    post:
      operationId: createBatch
      tags: [batches]
      summary: Submit up to 100 plan or sweep requests (one batch job)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/BatchRequest"}
            example:
              items:
                - {kind: plan, request: {track: bahrain, laps: 57, fuel_kg: 105}}
                - {kind: sweep, request: {track: bahrain, laps: 57, points: 5}}
      parameters:
        - {$ref: "#/components/parameters/IdempotencyKey"}
      responses:
        "409": {$ref: "#/components/responses/Conflict"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "202":
          description: Accepted; the items run in a batch job.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
            Location: {$ref: "#/components/headers/Location"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/BatchAccepted"}
        "200":
          description: An equal batch was submitted before.
          headers:
            Idempotent-Replayed: {$ref: "#/components/headers/IdempotentReplayed"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/BatchAccepted"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/batches/{id}:
    parameters:
      - {$ref: "#/components/parameters/Id"}
    get:
      operationId: getBatch
      tags: [batches]
      summary: A batch and each item's state and result link
      responses:
        "200":
          description: The batch.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/BatchObject"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
    delete:
      operationId: deleteBatch
      tags: [batches]
      summary: Delete a batch (with its items; their plans and sweeps stay)
      description: |
        Removes the stored object in one transaction (nothing else is removed); a request
        for the same inputs computes it again. Refused with 409 while a queued or running
        job computes it: cancel the job first.
      security: [{bearerAuth: []}]
      responses:
        "204": {description: Deleted.}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/batches/{id}/items/{n}:
    parameters:
      - {$ref: "#/components/parameters/Id"}
      - name: n
        in: path
        required: true
        description: The item's index in the request's `items` (0-based).
        schema: {type: integer, minimum: 0, maximum: 99}
    get:
      operationId: getBatchItem
      tags: [batches]
      summary: One item of a batch, with its result when done
      responses:
        "200":
          description: The item.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/BatchItem"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}

  # ---------------------------------------------------------------------------------------
  /v1/jobs:
    get:
      operationId: listJobs
      tags: [jobs]
      summary: List jobs, newest first, with filters
      parameters:
        - {$ref: "#/components/parameters/Cursor"}
        - name: state
          in: query
          schema: {$ref: "#/components/schemas/JobState"}
        - name: kind
          in: query
          schema: {$ref: "#/components/schemas/JobKind"}
        - name: limit
          in: query
          schema: {type: integer, minimum: 1, maximum: 1000, default: 100}
      responses:
        "200":
          description: The jobs.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/JobList"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
  /v1/jobs/{id}:
    parameters:
      - {$ref: "#/components/parameters/Id"}
    get:
      operationId: getJob
      tags: [jobs]
      summary: A job's state, progress, ETA, result link and error
      responses:
        "200":
          description: The job.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Job"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
  /v1/jobs/{id}/cancel:
    parameters:
      - {$ref: "#/components/parameters/Id"}
    post:
      operationId: cancelJob
      tags: [jobs]
      summary: Cancel a job (its solver workers are stopped)
      description: "No body (or `Content-Length: 0`). A job that has already ended is 409."
      responses:
        "202":
          description: The cancellation is under way; the job ends as `cancelled`.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Job"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/jobs/{id}/events:
    parameters:
      - {$ref: "#/components/parameters/Id"}
    get:
      operationId: streamJobEvents
      tags: [jobs]
      summary: A job's progress as server-sent events
      description: |
        `text/event-stream`: one `progress` event per change of the job, then one `done`
        event when it has ended; each event's `data` is the job document (schema `Job`,
        given as `x-event-data` below for validators).
      responses:
        "200":
          description: The event stream.
          content:
            text/event-stream:
              schema: {type: string}
              x-event-data: {$ref: "#/components/schemas/Job"}
              example: |
                event: progress
                data: {"id":"9f1c...","kind":"map_build","state":"running","progress_pct":12.5,...}

                event: done
                data: {"id":"9f1c...","kind":"map_build","state":"succeeded","progress_pct":100,...}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}

# =============================================================================================
components:
  securitySchemes:
    bearerAuth:
      type: http
      scheme: bearer
      description: Only when the server was started with a token; then every POST needs it.

  headers:
    Location:
      description: The URL of the stored object or job.
      schema: {type: string}
    ETag:
      description: >-
        A strong entity tag of the answer's bytes (a hash of them); send it back in
        `If-None-Match` to get 304 while it is unchanged.
      schema: {type: string, pattern: '^"[0-9a-f]{32}"$'}
    CacheControl:
      description: >-
        `public, max-age=31536000, immutable` for a content-addressed object that is ready (its id
        is the hash of its inputs and it never changes: stored tracks, cars and regulation sets,
        laps, maps, plans, sweeps, car fits, full-race solves, map artifacts); `no-cache`
        (revalidate with the ETag) for a pending or failed one and for built-in tracks, cars and
        regulation sets, whose files may change with the installation.
      schema: {type: string, enum: ["public, max-age=31536000, immutable", no-cache]}
    IdempotentReplayed:
      description: >-
        `true` when the answer is the one stored for the request's `Idempotency-Key` (a retry):
        the first request's status, Location and body, nothing run again.
      schema: {const: "true"}
    CacheStatus:
      description: >-
        `hit` when the answer came from the server's in-memory cache of finished plans and sweeps
        (the same bytes the stored object serialises to), `miss` when it was read from the store.
      schema: {type: string, enum: [hit, miss]}

  parameters:
    Id:
      name: id
      in: path
      required: true
      description: An object's or job's id (hex; objects are named by their inputs hash).
      schema: {type: string, pattern: "^[0-9a-f]{1,64}$"}
    CatalogId:
      name: id
      in: path
      required: true
      description: A built-in name (e.g. `bahrain`, `f1-2021`) or a stored object's id.
      schema: {type: string, pattern: "^[A-Za-z0-9._-]{1,100}$"}
    Limit:
      name: limit
      in: query
      schema: {type: integer, minimum: 1, maximum: 1000, default: 50}
    Offset:
      name: offset
      in: query
      deprecated: true
      description: >-
        Deprecated: skips this many objects (a page shifts when objects are created or deleted
        meanwhile); follow `next` instead. Not with `cursor` (400).
      schema: {type: integer, minimum: 0, maximum: 1000000000, default: 0}
    Cursor:
      name: cursor
      in: query
      description: >-
        Where the page starts: the position after the last item of the page whose `next` link
        carried it (opaque; 400 naming `?cursor` when it is not one the server gave). Pages in
        the list's order continue stably: objects created meanwhile are listed after the pages
        already read (jobs, newest first: before them), none twice and none skipped.
      schema: {type: string, pattern: "^[0-9a-f]{2,512}$"}
    IdempotencyKey:
      name: Idempotency-Key
      in: header
      description: >-
        Makes a retried POST safe: a request with the key of an earlier one (on the same
        endpoint) and the same body bytes is answered the first answer (its status, Location and
        body, with `Idempotent-Replayed: true`) and creates nothing; with another body it is 422
        `idempotency-key-reused`, and while the first is still being answered 409 `conflict`
        (with Retry-After). Only 2xx answers are kept; a refused request frees its key. Keys are
        kept 24 hours, durably (a restarted server still knows them); 1-255 characters of
        `[A-Za-z0-9._:-]` (a UUID fits), 400 naming the header otherwise.
      schema: {type: string, pattern: "^[A-Za-z0-9._:-]{1,255}$"}
    IfNoneMatch:
      name: If-None-Match
      in: header
      description: >-
        Entity tags (RFC 9110 §13.1.2: a comma-separated list, weak or strong, compared weakly,
        or `*`): 304 without a body when one names the answer's ETag.
      schema: {type: string}
    Samples:
      name: samples
      in: query
      description: Trajectories downsampled to at most this many nodes; 0 = all.
      schema: {type: integer, minimum: 0, maximum: 100000, default: 200}

  responses:
    NotModified:
      description: "`If-None-Match` named the answer's `ETag`: unchanged, no body."
      headers:
        ETag: {$ref: "#/components/headers/ETag"}
        Cache-Control: {$ref: "#/components/headers/CacheControl"}
    Forbidden:
      description: The object is built in (`builtin`, e.g. a map shipped in data/maps) and cannot be deleted.
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    BadRequest:
      description: |
        Malformed JSON (`malformed-json`), a malformed request (`malformed-request`: a body on a
        GET, two Content-Length headers, ...), a body beyond the JSON limits checked before any
        operation reads it (`body-too-complex`: nesting deeper than 64, more than 100000 values,
        an array of more than 10000 items or a string of more than 4 MiB; `errors[0].path` is
        the pointer of the offending value) or invalid fields (`invalid-field`: each in
        `errors` with its JSON pointer and the limit it broke; a number beyond double's range
        is one).
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
          examples:
            invalid:
              value:
                type: https://pitwall.dev/problems/invalid-field
                title: The request has invalid fields
                status: 400
                detail: "request body: step_m: is 0.1"
                errors:
                  - {path: /step_m, field: "request body: step_m", message: is 0.1,
                     limit: 0.5 <= step_m <= 50}
            malformed:
              value:
                type: https://pitwall.dev/problems/malformed-json
                title: Malformed JSON
                status: 400
                detail: "parse error at byte 21: unexpected end of input"
    Unauthorized:
      description: A write without the bearer token the server was started with.
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    NotFound:
      description: No such id (or route).
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    Conflict:
      description: >-
        The request conflicts with the object's state (`conflict`: cancelling an ended job,
        deleting an object a queued or running job computes, an `Idempotency-Key` whose first
        request is still being answered, with Retry-After).
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    LengthRequired:
      description: A body with Transfer-Encoding (chunked); it is not read.
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    PayloadTooLarge:
      description: |
        Content-Length above the limit (8 MiB by default; the body is not read), or a stored
        track, car, regulation set or grid file above its limit (2 MiB by default; checked
        before anything is written, `errors[0]` names the member and the limit).
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    UnsupportedMediaType:
      description: A body that is not `application/json`.
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    Unprocessable:
      description: |
        Physically impossible (`infeasible`, e.g. a fuel load that cannot finish the race, the
        least one that does in `errors[].limit`), the solver failed (`solver-failed`, with
        its status and reason in `detail`), or an `Idempotency-Key` sent before with another
        body (`idempotency-key-reused`, `errors[0].field` `Idempotency-Key`).
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
          example:
            type: https://pitwall.dev/problems/infeasible
            title: The request is physically impossible
            status: 422
            detail: "request body: fuel_kg: a fuel load of 40.00 kg is too small to finish: the maps'
              smallest fuel allocations over laps 1..57 need 88 kg and the reserve is 0 kg; the
              least fuel load that finishes is 88.000 kg"
            errors:
              - path: /fuel_kg
                field: "request body: fuel_kg"
                message: "a fuel load of 40.00 kg is too small to finish: the maps' smallest fuel
                  allocations over laps 1..57 need 88 kg and the reserve is 0 kg; the least fuel
                  load that finishes is 88.000 kg"
                limit: ">= 88.00 kg"
    RangeNotSatisfiable:
      description: |
        More than one byte range, or one outside the file (`range-not-satisfiable`;
        `Content-Range: bytes */<size>`).
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    HeadersTooLarge:
      description: Too many request headers or too many bytes of them.
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    Unavailable:
      description: |
        Overloaded (`overloaded`: the compute queue is full; retry after `Retry-After` seconds),
        shutting down (`shutting-down`), or storage is unavailable (`storage-unavailable`: the
        database refuses writes or a stored file cannot be written; nothing was stored).
      headers:
        Retry-After:
          description: Seconds to wait before retrying (always sent with `overloaded` and
            `storage-unavailable`).
          schema: {type: integer, minimum: 1}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    Timeout:
      description: The computation did not finish within its time limit; its solver was stopped.
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}

  schemas:
    # ---- Errors and envelopes ------------------------------------------------------------
    Problem:
      type: object
      description: An RFC 9457 problem document.
      required: [type, title, status, detail]
      properties:
        type:
          type: string
          pattern: "^https://pitwall\\.dev/problems/[a-z][a-z-]*$"
          description: |
            One of malformed-json, malformed-request, body-too-complex, invalid-field,
            unauthorized, not-found, conflict, length-required, payload-too-large,
            unsupported-media-type, range-not-satisfiable, headers-too-large, infeasible,
            solver-failed, overloaded, shutting-down, storage-unavailable, timeout,
            request-timeout, too-many-connections.
        title: {type: string}
        status: {type: integer, minimum: 400, maximum: 599}
        detail: {type: string}
        errors:
          type: array
          maxItems: 20
          items: {$ref: "#/components/schemas/FieldError"}
        errors_total:
          type: integer
          minimum: 21
          description: How many field problems the request had, when errors lists only the first 20.
      additionalProperties: false
    FieldError:
      type: object
      required: [path, message]
      properties:
        path:
          type: string
          description: JSON pointer of the bad field in the request body ("" when not in it).
          pattern: "^(/.*)?$"
        field: {type: string, description: The field as the use case named it.}
        message: {type: string}
        limit:
          type: [string, "null"]
          description: The limit the value broke (for `infeasible`, the least feasible value).
      additionalProperties: false

    Health:
      type: object
      required: [status, version]
      properties:
        status: {const: ok}
        version:
          type: string
          pattern: "^[0-9]+\\.[0-9]+\\.[0-9]+$"
          description: The software's version, as `pitwall --version` prints it; info.version above.
      additionalProperties: false
    Readiness:
      type: object
      required: [status]
      properties:
        status: {enum: [ready, not_ready]}
        failed:
          type: array
          description: The checks that failed; empty when ready.
          items: {enum: [database, database_writable, files_writable, workers, queue, accepting]}
        database: {type: boolean}
        database_writable: {type: boolean, description: The database takes a write transaction.}
        files_writable: {type: boolean, description: A file can be made in the stored files' folder.}
        workers: {type: integer, minimum: 0}
        queue_depth: {type: integer, minimum: 0}
        queue_running: {type: integer, minimum: 0}
        queue_capacity: {type: integer, minimum: 0}
        accepting: {type: boolean}

    Timestamp:
      type: string
      description: RFC 3339, UTC.
      pattern: "^\\d{4}-\\d{2}-\\d{2}[T ]\\d{2}:\\d{2}:\\d{2}(\\.\\d+)?(Z|[+-]\\d{2}:?\\d{2})?$"
    Hash:
      type: string
      pattern: "^[0-9a-f]{16,64}$"
    ObjectKind:
      enum: [track, car, regulations, lap, map, plan, sweep, mpc_session, batch, car_fit,
             race_direct]
    ObjectStatus:
      enum: [ready, pending, failed]
      description: "`pending`: a map being built or a plan being post-evaluated."
    StoredObject:
      type: object
      description: |
        The envelope of every stored object: the request as received (after defaults) and the
        use case's result document (the JSON `pitwall ... --format json` prints).
      required: [id, kind, inputs_hash, status, created_at, updated_at, request, result]
      properties:
        id: {$ref: "#/components/schemas/Hash"}
        kind: {$ref: "#/components/schemas/ObjectKind"}
        inputs_hash:
          $ref: "#/components/schemas/Hash"
          description: SHA-256 of the kind, the canonical request and the software version.
        status: {$ref: "#/components/schemas/ObjectStatus"}
        created_at: {$ref: "#/components/schemas/Timestamp"}
        updated_at: {$ref: "#/components/schemas/Timestamp"}
        request:
          type: [object, "null"]
          description: Null for a built-in (a map shipped in data/maps).
        result: {}
        url: {type: string}
        builtin:
          type: boolean
          description: Maps only; true for a map shipped with the server (data/maps).
        name:
          type: string
          description: A built-in map's name (its file in data/maps).
    CatalogObject:
      type: object
      description: |
        The one envelope of tracks, cars and regulation sets, built-in (data/: the id is the
        name, inputs_hash that of the file's content, the times the file's, request null) or
        stored through the API (builtin false, the id a hash).
      required: [id, kind, builtin, inputs_hash, status, created_at, updated_at, request, result]
      properties:
        id: {type: string, pattern: "^[A-Za-z0-9._-]{1,100}$"}
        kind: {enum: [track, car, regulations]}
        builtin: {type: boolean}
        inputs_hash: {$ref: "#/components/schemas/Hash"}
        status: {const: ready}
        created_at: {$ref: "#/components/schemas/Timestamp"}
        updated_at: {$ref: "#/components/schemas/Timestamp"}
        request: {type: [object, "null"]}
        result: {type: object}
        url: {type: string}
    ObjectSummary:
      type: object
      description: >-
        A list entry: the envelope without its result. `builtin`: a map shipped with the server
        (data/maps; its times the file's, request null), listed on the first page before the
        stored objects and not counted in `limit`.
      required: [id, kind, inputs_hash, status, created_at, updated_at, url]
      properties:
        id: {$ref: "#/components/schemas/Hash"}
        kind: {$ref: "#/components/schemas/ObjectKind"}
        builtin: {type: boolean}
        name:
          type: string
          description: A built-in map's name (its file in data/maps, e.g. `bahrain-default`).
        inputs_hash: {$ref: "#/components/schemas/Hash"}
        status: {$ref: "#/components/schemas/ObjectStatus"}
        created_at: {$ref: "#/components/schemas/Timestamp"}
        updated_at: {$ref: "#/components/schemas/Timestamp"}
        request: {type: [object, "null"]}
        url: {type: string}
        result:
          not: {}
          description: Never present (a list entry has no result).
    ObjectPage:
      example:
        {
         "items": [
          {
           "created_at": "2026-12-13T18:02:24.965Z",
           "id": "fc268f0b96563675568f74a988ac74be245839794f226dde3ed9dc5014f95fd8",
           "inputs_hash": "fc268f0b96563675568f74a988ac74be245839794f226dde3ed9dc5014f95fd8",
           "kind": "plan",
           "request": {
            "laps": 57,
            "track": "bahrain"
           },
           "status": "ready",
           "updated_at": "2026-12-13T18:02:24.965Z",
           "url": "/v1/plans/fc268f0b96563675568f74a988ac74be245839794f226dde3ed9dc5014f95fd8"
          }
         ],
         "limit": 50,
         "offset": 0,
         "next": null
        }
      type: object
      required: [items, limit, offset, next]
      properties:
        items:
          type: array
          items: {$ref: "#/components/schemas/ObjectSummary"}
        limit: {type: integer, minimum: 1, maximum: 1000}
        offset: {type: integer, minimum: 0}
        next:
          type: [string, "null"]
          description: The next page (same limit, a cursor); null on the last page.

    JobKind: {enum: [map_build, post_evaluation, batch, car_fit, race_direct]}
    JobState: {enum: [queued, running, succeeded, failed, cancelled]}
    Job:
      type: object
      required: [id, kind, state, progress_pct, done, total, eta_s, result_url, error,
                 created_at, updated_at]
      properties:
        id: {$ref: "#/components/schemas/Hash"}
        kind: {$ref: "#/components/schemas/JobKind"}
        state: {$ref: "#/components/schemas/JobState"}
        progress_pct: {type: number, minimum: 0, maximum: 100}
        done: {type: integer, minimum: 0, description: "Units of work done (lap solves, items)."}
        total: {type: integer, minimum: 0}
        eta_s: {type: [number, "null"], minimum: 0}
        result_url: {type: [string, "null"], description: Set when the job succeeded.}
        error:
          description: The problem document when the job failed.
          oneOf:
            - {type: "null"}
            - {$ref: "#/components/schemas/Problem"}
        object_id: {type: string, description: The object the job computes.}
        detail:
          type: [object, "null"]
          description: >-
            What the job is doing now, for the kinds that say: a full-race solve (race_direct)
            reports its mass-profile iteration (iteration, 1-based) and either the Ipopt iterate
            of the solve running (iteration_done false; nlp_iteration, objective_s, inf_pr,
            inf_du, mu, which falls towards the tolerance as the solve nears its end) or that
            iteration's end (iteration_done true; race_time_s, mass_change_kg), with
            nlp_iterations and wall_time_s in both, a few times a second at most; a car fit its
            stage, iteration and cost; an adaptive map build its phase: sampling (round,
            solves against max_solves, which done and total count, resumed, solved, failed,
            points_per_s, estimated_rmse_s once a round was fitted, round_done at a round's
            end) or validation (grid, points of total, resumed, failed, points_per_s, eta_s).
            Null for the other kinds.
          properties:
            iteration: {type: integer, minimum: 0}
            iteration_done: {type: boolean}
            nlp_iteration: {type: integer, minimum: 0}
            objective_s: {type: number}
            inf_pr: {type: number, minimum: 0}
            inf_du: {type: number, minimum: 0}
            mu: {type: number, minimum: 0}
            race_time_s: {type: number}
            mass_change_kg: {type: number, minimum: 0}
            nlp_iterations: {type: integer, minimum: 0}
            wall_time_s: {type: number, minimum: 0}
            stage: {type: string}
            cost: {type: [number, "null"]}
            phase: {enum: [sampling, validation]}
            round: {type: integer, minimum: 0}
            solves: {type: integer, minimum: 0}
            max_solves: {type: integer, minimum: 1}
            resumed: {type: integer, minimum: 0}
            solved: {type: integer, minimum: 0}
            failed: {type: integer, minimum: 0}
            points_per_s: {type: number, minimum: 0}
            estimated_rmse_s: {type: [number, "null"], minimum: 0}
            round_done: {type: boolean}
            grid: {type: string}
            points: {type: integer, minimum: 0}
            total: {type: integer, minimum: 0}
            eta_s: {type: [number, "null"]}
        created_at: {$ref: "#/components/schemas/Timestamp"}
        updated_at: {$ref: "#/components/schemas/Timestamp"}
      example:
        id: 3f2a9c0e5d1b4a7f8e6c2b1a0f9e8d7c
        kind: map_build
        state: running
        progress_pct: 42.5
        done: 935
        total: 2200
        eta_s: 5310.2
        result_url: null
        error: null
        object_id: 6c0d1e2f3a4b5c6d7e8f9a0b1c2d3e4f5a6b7c8d9e0f1a2b3c4d5e6f7a8b9c0d
        detail: null
        created_at: "2025-05-01T12:00:00Z"
        updated_at: "2025-05-01T13:10:21Z"
    JobList:
      type: object
      required: [items, limit, next]
      properties:
        items:
          type: array
          items: {$ref: "#/components/schemas/Job"}
        limit: {type: integer, minimum: 1, maximum: 1000}
        next:
          type: [string, "null"]
          description: The next page (older jobs; same filters and limit); null on the last page.
    JobAccepted:
      example:
        {
         "job": {
          "created_at": "2026-12-13T18:02:25.811Z",
          "done": 0,
          "error": null,
          "eta_s": null,
          "id": "c313bd4f8d2c3bbca8ef25f45c35d327",
          "kind": "map_build",
          "object_id": "1e3c33a942cbf4de455ace35dddcdddbb74443946cd24bc6dc6e6d96e690a2a0",
          "progress_pct": 0.0,
          "result_url": null,
          "state": "running",
          "total": 0,
          "updated_at": "2026-12-13T18:02:25.836Z"
         },
         "map_id": "1e3c33a942cbf4de455ace35dddcdddbb74443946cd24bc6dc6e6d96e690a2a0",
         "url": "/v1/maps/1e3c33a942cbf4de455ace35dddcdddbb74443946cd24bc6dc6e6d96e690a2a0"
        }
      type: object
      description: A job was started (or is running) for the object at `url`.
      required: [job, url]
      properties:
        job: {$ref: "#/components/schemas/Job"}
        url: {type: string}
        map_id: {$ref: "#/components/schemas/Hash"}
        plan_id: {$ref: "#/components/schemas/Hash"}
        sweep_id: {$ref: "#/components/schemas/Hash"}
        fit_id: {$ref: "#/components/schemas/Hash"}

    # ---- Catalog -------------------------------------------------------------------------
    CatalogEntry:
      type: object
      required: [id, name, builtin]
      properties:
        id: {type: string}
        name: {type: string}
        builtin: {type: boolean}
    CatalogList:
      type: object
      required: [items]
      properties:
        items:
          type: array
          items: {$ref: "#/components/schemas/CatalogEntry"}
    TrackEntry:
      type: object
      required: [id, name, builtin, length_m, source]
      properties:
        id: {type: string}
        name: {type: string}
        builtin: {type: boolean}
        length_m: {type: number, exclusiveMinimum: 0}
        source: {enum: [built-in, racing-line csv, segment description]}
    TrackList:
      type: object
      required: [items]
      properties:
        items:
          type: array
          items: {$ref: "#/components/schemas/TrackEntry"}

    Segment:
      type: object
      description: One piece of a segment description (docs/tracks.md).
      required: [kind, length_m]
      properties:
        kind: {enum: [straight, arc, clothoid]}
        length_m: {type: number, exclusiveMinimum: 0}
        radius_m: {type: number, description: "arc: at least 1 / the largest curvature"}
        turn: {enum: [left, right]}
        curvature_start_per_m: {type: number}
        curvature_end_per_m: {type: number}
        slope_rad: {type: number, minimum: -0.35, maximum: 0.35, default: 0}
      oneOf:
        - properties: {kind: {const: straight}}
          additionalProperties: false
          patternProperties: {"^(kind|length_m|slope_rad)$": {}}
        - properties: {kind: {const: arc}}
          required: [radius_m, turn]
          additionalProperties: false
          patternProperties: {"^(kind|length_m|radius_m|turn|slope_rad)$": {}}
        - properties: {kind: {const: clothoid}}
          required: [curvature_start_per_m, curvature_end_per_m]
          additionalProperties: false
          patternProperties:
            "^(kind|length_m|curvature_start_per_m|curvature_end_per_m|slope_rad)$": {}
    SegmentDescription:
      type: object
      description: A track as segments (the format of data/tracks/*.json).
      required: [name, segments]
      properties:
        name: {type: string, minLength: 1, maxLength: 4194304}
        length_m: {type: number, exclusiveMinimum: 0, description: Optional; checked when given.}
        pit_entry_m: {type: number, minimum: 0}
        pit_exit_m: {type: number, minimum: 0}
        derived_from: {type: object, description: How the description was derived from a line.}
        segments:
          type: array
          maxItems: 10000
          minItems: 1
          items: {$ref: "#/components/schemas/Segment"}
      additionalProperties: false
    TrackCreate:
      type: object
      description: Exactly one of `csv` and `segments`.
      required: [name]
      properties:
        name: {type: string, minLength: 1, maxLength: 64, pattern: "^[a-z0-9._-]{1,64}$"}
        csv:
          type: string
          maxLength: 2097152
          description: |
            A racing-line CSV: a header naming the columns (`x_m,y_m`, optionally
            `w_tr_right_m,w_tr_left_m`, `slope_rad`), then at least 10 points in driving order
            forming a closed loop.
        segments: {$ref: "#/components/schemas/SegmentDescription"}
      oneOf:
        - required: [csv]
        - required: [segments]
      additionalProperties: false
    TrackSummary:
      type: object
      description: What `pitwall track show --format json` prints (sampled at 5 m).
      required: [name, kind, length_m, samples, step_m, corners]
      properties:
        name: {type: string}
        kind: {enum: [builtin, segments, line]}
        length_m: {type: number, exclusiveMinimum: 0}
        samples: {type: integer, minimum: 4}
        step_m: {type: number, exclusiveMinimum: 0}
        pit_entry_m: {type: [number, "null"]}
        pit_exit_m: {type: [number, "null"]}
        heading_change_deg: {type: number}
        min_radius_m: {type: [number, "null"]}
        segments:
          oneOf:
            - {type: "null"}
            - type: object
              properties:
                straights: {type: integer}
                arcs: {type: integer}
                clothoids: {type: integer}
                total: {type: integer}
        derived_from:
          type: object
          properties:
            line_file: {type: string}
            line_length_m: {type: number}
        line:
          type: object
          properties:
            points: {type: integer}
            has_widths: {type: boolean}
            min_track_width_m: {type: [number, "null"]}
            has_slope: {type: boolean}
            dropped_closing_repeat: {type: boolean}
        corners:
          type: array
          items:
            type: object
            required: [number, s_apex_m, min_radius_m, turn]
            properties:
              number: {type: integer, minimum: 1}
              s_apex_m: {type: number}
              min_radius_m: {type: number}
              turn: {enum: [left, right]}
              s_start_m: {type: number}
              s_end_m: {type: number}
        file:
          not: {}
          description: Never present (results show no file paths).
    TrackResult:
      type: object
      required: [source, summary]
      properties:
        source: {enum: [built-in, racing-line csv, segment description]}
        summary: {$ref: "#/components/schemas/TrackSummary"}
      additionalProperties: false
    TrackObject:
      example:
        {
         "builtin": true,
         "created_at": "2026-12-13T15:10:41Z",
         "id": "bahrain",
         "inputs_hash": "60e71d4ba7c6ee930c0f3c29a98ff287b3a4c737a17849813b289e5b223d4ac7",
         "kind": "track",
         "request": null,
         "result": {
          "source": "built-in",
          "summary": {
           "corners": [
            {
             "min_radius_m": 26.4,
             "number": 1,
             "s_apex_m": 740.1,
             "s_end_m": 792.6,
             "s_start_m": 682.6,
             "turn": "right"
            },
            {
             "min_radius_m": 48.1,
             "number": 2,
             "s_apex_m": 830.1,
             "s_end_m": 892.6,
             "s_start_m": 797.6,
             "turn": "left"
            }
           ],
           "derived_from": {
            "line_file": "../shared/tracks/racelines/Sakhir.csv",
            "line_length_m": 5355.429
           },
           "heading_change_deg": -364.043,
           "kind": "builtin",
           "length_m": 5355.429,
           "min_radius_m": 26.43,
           "name": "bahrain",
           "pit_entry_m": 5010.0,
           "pit_exit_m": 790.0,
           "samples": 1071,
           "segments": {
            "arcs": 12,
            "clothoids": 63,
            "straights": 5,
            "total": 80
           },
           "step_m": 5.000400560224089
          }
         },
         "status": "ready",
         "updated_at": "2026-12-13T15:10:41Z"
        }
      allOf:
        - {$ref: "#/components/schemas/CatalogObject"}
        - properties:
            kind: {const: track}
            request:
              oneOf:
                - {type: "null"}
                - {$ref: "#/components/schemas/TrackCreate"}
            result: {$ref: "#/components/schemas/TrackResult"}

    Car:
      examples:
        - {
           "name": "f1-2021",
           "description": "f1-2021-public with c1, c3, d1_traction, d3_traction, d1_braking, d3_braking, cd0 identified by `pitwall car fit` from bahrain-2021-race-lap56.csv on the line 'Sakhir' (docs/car-fit.md); the inputs, conditions and metrics of the fit are in provenance.",
           "mass_car_kg": 752.0,
           "mass_nominal_kg": 800.0,
           "fuel_tank_capacity_kg": 110.0,
           "gravity_mps2": 9.81,
           "cd0_kg_per_m": 1.1085,
           "cd1_kg": 40.0,
           "c_roll": 0.015,
           "c_s": 0.95,
           "h_lhv_j_per_kg": 43440000.0,
           "p_aux_w": 1500.0,
           "engine": {
            "eta_e_wg_closed": 0.489,
            "eta_e_wg_open": 0.5097,
            "p_e0_w": 40000.0
           },
           "mgu_h": {
            "eta_h_wg_closed": -0.0497,
            "eta_h_wg_open": 0.0,
            "alpha_per_w": 8.0e-07
           },
           "mgu_k": {
            "power_max_w": 120000.0,
            "alpha_per_w": 4.2e-07
           },
           "battery": {
            "alpha_per_w": 2.5e-07
           },
           "envelope": {
            "lateral": {
             "c1_n_s2_per_m2": 7.0486,
             "c2_n_s_per_m": 50.4,
             "c3_n": 10400.84
            },
            "traction": {
             "d1_n_s2_per_m2": 1.3113,
             "d2_n_s_per_m": 0.0,
             "d3_n": 9091.52
            },
            "braking": {
             "d1_n_s2_per_m2": 1.0353,
             "d2_n_s_per_m": 0.0,
             "d3_n": 16026.05
            }
           },
           "brake_balance": {
            "k_bb_tot": 0.75,
            "k_bb_fric": 1.0
           }
          }
        - {
           "name": "f1-2021-public",
           "description": "2014-2021 hybrid F1 car from public figures only (shared/reference/car-f1-2021.md), brake balance per the paper's eqs. (51), (55). Values and sources: docs/model.md. Numeric tests use this file.",
           "mass_car_kg": 752.0,
           "mass_nominal_kg": 800.0,
           "fuel_tank_capacity_kg": 110.0,
           "gravity_mps2": 9.81,
           "cd0_kg_per_m": 0.92,
           "cd1_kg": 40.0,
           "c_roll": 0.015,
           "c_s": 0.95,
           "h_lhv_j_per_kg": 43440000.0,
           "p_aux_w": 1500.0,
           "engine": {
            "eta_e_wg_closed": 0.489,
            "eta_e_wg_open": 0.5097,
            "p_e0_w": 40000.0
           },
           "mgu_h": {
            "eta_h_wg_closed": -0.0497,
            "eta_h_wg_open": 0.0,
            "alpha_per_w": 8.0e-07
           },
           "mgu_k": {
            "power_max_w": 120000.0,
            "alpha_per_w": 4.2e-07
           },
           "battery": {
            "alpha_per_w": 2.5e-07
           },
           "envelope": {
            "lateral": {
             "c1_n_s2_per_m2": 2.68,
             "c2_n_s_per_m": 50.4,
             "c3_n": 14126.0
            },
            "traction": {
             "d1_n_s2_per_m2": 1.8,
             "d2_n_s_per_m": 0.0,
             "d3_n": 9300.0
            },
            "braking": {
             "d1_n_s2_per_m2": 2.32,
             "d2_n_s_per_m": 0.0,
             "d3_n": 14126.0
            }
           },
           "brake_balance": {
            "k_bb_tot": 0.75,
            "k_bb_fric": 1.0
           }
          }
      type: object
      description: |
        A car (data/cars/*.json; docs/model.md), validated exactly as the files are. The ranges
        are the engine's (engine/model/car.hpp, the ones the lap solver applies); cross-checks (e.g. eta_e + |eta_h| < 1, alpha_k x P_k,max < 0.5,
        k_bb_tot x k_bb_fric <= 1, 0.5 m_car <= m_nominal <= 2 m_car) are reported the same way.
      required: [name, mass_car_kg, mass_nominal_kg, fuel_tank_capacity_kg, gravity_mps2,
                 cd0_kg_per_m, cd1_kg, c_roll, c_s, h_lhv_j_per_kg, p_aux_w, engine, mgu_h,
                 mgu_k, battery, envelope, brake_balance]
      properties:
        name: {type: string, minLength: 1, maxLength: 64, pattern: "^[a-z0-9._-]{1,64}$"}
        description: {type: string, maxLength: 4194304}
        mass_car_kg: {type: number, exclusiveMinimum: 0, maximum: 5000, description: Car and driver without fuel.}
        mass_nominal_kg: {type: number, exclusiveMinimum: 0, maximum: 10000}
        fuel_tank_capacity_kg: {type: number, minimum: 0, maximum: 500}
        gravity_mps2: {type: number, minimum: 9.7, maximum: 9.9}
        cd0_kg_per_m: {type: number, exclusiveMinimum: 0, maximum: 10, description: "Drag, F_d = cd0 v^2 (14)."}
        cd1_kg: {type: number, minimum: 0, maximum: 1000}
        c_roll: {type: number, minimum: 0, maximum: 0.1}
        c_s: {type: number, minimum: 0.001, maximum: 1}
        h_lhv_j_per_kg: {type: number, exclusiveMinimum: 0, maximum: 150000000}
        p_aux_w: {type: number, minimum: 0, maximum: 50000}
        engine:
          type: object
          required: [eta_e_wg_closed, eta_e_wg_open, p_e0_w]
          properties:
            eta_e_wg_closed: {type: number, minimum: 0.001, exclusiveMaximum: 1}
            eta_e_wg_open: {type: number, minimum: 0.001, exclusiveMaximum: 1}
            p_e0_w: {type: number, minimum: 0, maximum: 1000000}
          additionalProperties: false
        mgu_h:
          description: null for a car without an MGU-H.
          oneOf:
            - {type: "null"}
            - type: object
              required: [eta_h_wg_closed, eta_h_wg_open, alpha_per_w]
              properties:
                eta_h_wg_closed: {type: number, exclusiveMinimum: -1, maximum: 0}
                eta_h_wg_open: {type: number, exclusiveMinimum: -1, maximum: 0}
                alpha_per_w: {type: number, minimum: 0, maximum: 0.00001}
              additionalProperties: false
        mgu_k:
          type: object
          required: [power_max_w, alpha_per_w]
          properties:
            power_max_w: {type: number, minimum: 0, maximum: 2000000}
            alpha_per_w: {type: number, minimum: 0, maximum: 0.00001}
          additionalProperties: false
        battery:
          type: object
          required: [alpha_per_w]
          properties:
            alpha_per_w: {type: number, minimum: 0, maximum: 0.00001}
          additionalProperties: false
        envelope:
          type: object
          required: [lateral, traction, braking]
          properties:
            lateral:
              type: object
              required: [c1_n_s2_per_m2, c2_n_s_per_m, c3_n]
              properties:
                c1_n_s2_per_m2: {type: number, minimum: 0, maximum: 100}
                c2_n_s_per_m: {type: number, minimum: 0, maximum: 10000}
                c3_n: {type: number, exclusiveMinimum: 0, maximum: 1000000}
              additionalProperties: false
            traction: {$ref: "#/components/schemas/EnvelopeAxisD"}
            braking: {$ref: "#/components/schemas/EnvelopeAxisD"}
          additionalProperties: false
        brake_balance:
          type: object
          required: [k_bb_tot, k_bb_fric]
          properties:
            k_bb_tot: {type: number, exclusiveMinimum: 0, maximum: 10}
            k_bb_fric: {type: number, exclusiveMinimum: 0, maximum: 10}
          additionalProperties: false
        straight_mode:
          description: >-
            Movable wings (2026 B7.1): Straight Mode's factors on cd0 and on the envelope's v^2
            terms c1, d1 against Corner Mode. null or absent: a car without movable wings.
          oneOf:
            - {type: "null"}
            - type: object
              required: [drag_factor, downforce_factor]
              properties:
                drag_factor: {type: number, exclusiveMinimum: 0, maximum: 1}
                downforce_factor: {type: number, minimum: 0, maximum: 1}
              additionalProperties: false
        provenance:
          type: object
          description: >-
            Where an identified car came from (written by `pitwall car fit` and POST /v1/cars/fits):
            the telemetry files and their SHA-256, the line, the conditions, the start car, every
            fitted parameter with its start, step-1 and fitted value and standard error, the
            alignment, the fit's metrics and stages. Optional; kept as it is.
      additionalProperties: false
    EnvelopeAxisD:
      type: object
      required: [d1_n_s2_per_m2, d2_n_s_per_m, d3_n]
      properties:
        d1_n_s2_per_m2: {type: number, minimum: 0, maximum: 100}
        d2_n_s_per_m: {type: number, minimum: 0, maximum: 10000}
        d3_n: {type: number, exclusiveMinimum: 0, maximum: 1000000}
      additionalProperties: false
    CarObject:
      example:
        {
         "builtin": true,
         "created_at": "2026-12-13T16:10:24Z",
         "id": "f1-2021",
         "inputs_hash": "9e72d4a3527da61b755b74f7ecef3c0de9ae1d0e4374fee42cf528264fcd50f8",
         "kind": "car",
         "request": null,
         "result": {
          "document": {
           "battery": {
            "alpha_per_w": 2.5e-07
           },
           "brake_balance": {
            "k_bb_fric": 1.0,
            "k_bb_tot": 0.75
           },
           "c_roll": 0.015,
           "c_s": 0.95,
           "cd0_kg_per_m": 1.104,
           "cd1_kg": 40.0,
           "description": "f1-2021-public with c1, c3, d1_traction, d3_traction, d1_braking, d3_braking, cd0 identified by `pitwall car fit` from bahrain-2021-race-lap56.csv on the line 'Sakhir' (docs/car-fit.md); the inputs, conditions and metrics of the fit are in provenance.",
           "engine": {
            "eta_e_wg_closed": 0.3912,
            "eta_e_wg_open": 0.40776,
            "p_e0_w": 40000.0
           },
           "envelope": {
            "braking": {
             "d1_n_s2_per_m2": 2.32,
             "d2_n_s_per_m": 0.0,
             "d3_n": 14126.0
            },
            "lateral": {
             "c1_n_s2_per_m2": 2.68,
             "c2_n_s_per_m": 50.4,
             "c3_n": 14126.0
            },
            "traction": {
             "d1_n_s2_per_m2": 1.8,
             "d2_n_s_per_m": 0.0,
             "d3_n": 9300.0
            }
           },
           "fuel_tank_capacity_kg": 110.0,
           "gravity_mps2": 9.81,
           "h_lhv_j_per_kg": 43440000.0,
           "mass_car_kg": 752.0,
           "mass_nominal_kg": 800.0,
           "mgu_h": {
            "alpha_per_w": 8.0e-07,
            "eta_h_wg_closed": -0.0497,
            "eta_h_wg_open": 0.0
           },
           "mgu_k": {
            "alpha_per_w": 4.2e-07,
            "power_max_w": 120000.0
           },
           "name": "f1-2021",
           "p_aux_w": 1500.0
          },
          "source": "built-in"
         },
         "status": "ready",
         "updated_at": "2026-12-13T16:10:24Z"
        }
      allOf:
        - {$ref: "#/components/schemas/CatalogObject"}
        - properties:
            kind: {const: car}
            request:
              oneOf:
                - {type: "null"}
                - {$ref: "#/components/schemas/Car"}
            result:
              allOf:
                - {$ref: "#/components/schemas/CatalogDocumentResult"}
                - properties:
                    document: {$ref: "#/components/schemas/Car"}

    Regulations:
      examples:
        - {
           "name": "f1-2014-2021",
           "description": "FIA F1 hybrid power-unit era 2014-2021, at its 2021 values (race fuel 110 kg from 2019, minimum mass 752 kg in 2021). Sources: docs/model.md.",
           "fuel_mass_flow_max_kg_per_h": 100.0,
           "fuel_energy_flow_max_mj_per_h": null,
           "mgu_h_allowed": true,
           "mgu_k": {
            "power_max_w": 120000.0,
            "limit_measured_at": "mechanical",
            "deploy_taper": null
           },
           "battery_window_j": 4000000.0,
           "es_to_k_max_per_lap_j": 4000000.0,
           "k_to_es_max_per_lap_j": 2000000.0,
           "race_fuel_max_kg": 110.0,
           "minimum_mass_kg": 752.0,
           "pit_lane_speed_limit_kph": 80.0
          }
        - {
           "name": "f1-2026",
           "description": "FIA F1 2026 power-unit rules as publicly reported (shared/reference/regulations-2026.md): fuel energy-flow limit, no MGU-H, 350 kW DC MGU-K with a speed taper, 8.5 MJ recharge per race lap, no per-lap deploy or per-race fuel limit; 250 kW full-throttle harvest (superclip, before the Miami package), the Overtake curve with +0.5 MJ recharge, active aero (Straight Mode in the track's activation zones). Not modelled: Boost, power-limited sectors, ramp rates, rpm-dependent fuel caps, qualifying recharge limits. Sources: docs/model.md.",
           "fuel_mass_flow_max_kg_per_h": null,
           "fuel_energy_flow_max_mj_per_h": 3000.0,
           "mgu_h_allowed": false,
           "mgu_k": {
            "power_max_w": 350000.0,
            "limit_measured_at": "dc",
            "deploy_taper": [
             {
              "v_kph": 290.0,
              "p_max_w": 350000.0
             },
             {
              "v_kph": 340.0,
              "p_max_w": 100000.0
             },
             {
              "v_kph": 345.0,
              "p_max_w": 0.0
             }
            ],
            "overtake_taper": [
             {
              "v_kph": 337.5,
              "p_max_w": 350000.0
             },
             {
              "v_kph": 355.0,
              "p_max_w": 0.0
             }
            ],
            "full_throttle_harvest_max_w": 250000.0
           },
           "battery_window_j": 4000000.0,
           "es_to_k_max_per_lap_j": null,
           "k_to_es_max_per_lap_j": 8500000.0,
           "overtake_recharge_bonus_j": 500000.0,
           "active_aero": true,
           "race_fuel_max_kg": null,
           "minimum_mass_kg": 768.0,
           "pit_lane_speed_limit_kph": 80.0,
           "map_grids": {"nominal": "f1-2026", "pit": "f1-2026-pit"}
          }
      type: object
      description: A regulation set (data/regulations/*.json; docs/model.md). null = no limit.
      required: [name, fuel_mass_flow_max_kg_per_h, fuel_energy_flow_max_mj_per_h, mgu_h_allowed,
                 mgu_k, battery_window_j, es_to_k_max_per_lap_j, k_to_es_max_per_lap_j,
                 race_fuel_max_kg, minimum_mass_kg, pit_lane_speed_limit_kph]
      properties:
        name: {type: string, minLength: 1, maxLength: 64, pattern: "^[a-z0-9._-]{1,64}$"}
        description: {type: string, maxLength: 4194304}
        fuel_mass_flow_max_kg_per_h:
          type: [number, "null"]
          exclusiveMinimum: 0
          maximum: 1000
          description: At least one of the two fuel-flow limits must be set.
        fuel_energy_flow_max_mj_per_h: {type: [number, "null"], exclusiveMinimum: 0, maximum: 100000}
        mgu_h_allowed: {type: boolean}
        mgu_k:
          type: object
          required: [power_max_w, limit_measured_at, deploy_taper]
          properties:
            power_max_w: {type: [number, "null"], minimum: 0, maximum: 2000000}
            limit_measured_at: {enum: [mechanical, dc]}
            deploy_taper:
              description: MGU-K power limit against speed (v_kph increasing), or null.
              oneOf:
                - {type: "null"}
                - type: array
                  maxItems: 10000
                  minItems: 1
                  items:
                    type: object
                    required: [v_kph, p_max_w]
                    properties:
                      v_kph: {type: number, exclusiveMinimum: 0, maximum: 500}
                      p_max_w: {type: number, minimum: 0, maximum: 2000000}
                    additionalProperties: false
            overtake_taper:
              description: >-
                The Overtake deploy limit against speed (2026 C5.2.8(ii)), replacing deploy_taper
                on a lap with Overtake; null or absent: no Overtake.
              oneOf:
                - {type: "null"}
                - type: array
                  maxItems: 10000
                  minItems: 1
                  items:
                    type: object
                    required: [v_kph, p_max_w]
                    properties:
                      v_kph: {type: number, exclusiveMinimum: 0, maximum: 500}
                      p_max_w: {type: number, minimum: 0, maximum: 2000000}
                    additionalProperties: false
            full_throttle_harvest_max_w:
              type: [number, "null"]
              minimum: 0
              maximum: 2000000
              description: >-
                MGU-K harvest limit at full throttle (2026 C5.12.4, "superclip"), measured as
                power_max_w; null or absent: no such rule.
          additionalProperties: false
        battery_window_j: {type: number, exclusiveMinimum: 0, maximum: 100000000}
        es_to_k_max_per_lap_j: {type: [number, "null"], minimum: 0, maximum: 100000000}
        k_to_es_max_per_lap_j: {type: [number, "null"], minimum: 0, maximum: 100000000}
        overtake_recharge_bonus_j:
          type: number
          minimum: 0
          maximum: 100000000
          description: Extra MGU-K -> store energy on a lap with Overtake (2026 C5.2.10); absent 0.
        active_aero:
          type: boolean
          description: >-
            The wings move between Corner and Straight Mode in the track's activation zones
            (2026 B7.1); absent false.
        race_fuel_max_kg: {type: [number, "null"], exclusiveMinimum: 0, maximum: 500}
        minimum_mass_kg: {type: number, exclusiveMinimum: 0, maximum: 5000}
        pit_lane_speed_limit_kph: {type: number, exclusiveMinimum: 0, maximum: 400}
        map_grids:
          type: object
          description: >-
            The lap-time map grids of the rules' era (docs/maps.md), used when a map build or a
            race request names no grid; absent: "default" and "pit" (2014-21).
          properties:
            nominal: {type: string, minLength: 1, description: Grid of normal laps.}
            pit: {type: string, minLength: 1, description: Grid of in-laps and out-laps.}
          additionalProperties: false
      additionalProperties: false
    RegulationsObject:
      allOf:
        - {$ref: "#/components/schemas/CatalogObject"}
        - properties:
            kind: {const: regulations}
            request:
              oneOf:
                - {type: "null"}
                - {$ref: "#/components/schemas/Regulations"}
            result:
              allOf:
                - {$ref: "#/components/schemas/CatalogDocumentResult"}
                - properties:
                    document: {$ref: "#/components/schemas/Regulations"}
    CatalogDocumentResult:
      type: object
      description: |
        A car or regulation set, built-in or stored: where it came from and the document as
        its file holds it (a built-in's file, a stored one's request body; POST it back to
        store a variant).
      required: [source, document]
      properties:
        source: {enum: [built-in, request]}
        document: {type: object}
      additionalProperties: false

    # ---- Laps ----------------------------------------------------------------------------
    NameOrId:
      type: string
      minLength: 1
      pattern: "^[A-Za-z0-9._-]{1,100}$"
      description: A built-in name or the id of an object stored through this API (never a path).
    LapVariant:
      description: >-
        The lap problem's variant (api/lap_resolve.cpp): nominal, with the battery path bounds
        (40)-(41) (bounds), or a pit-lane lap (in-lap, out-lap), optionally with the bounds.
      enum: [nominal, bounds, in-lap, out-lap, in-lap-bounds, out-lap-bounds]
    MapVariant:
      description: >-
        A lap-time map's variant (api/map_build.cpp): normal laps, pit-lane laps, or laps with
        Overtake (2026).
      enum: [nominal, in-lap, out-lap, overtake]
    LapKind:
      description: >-
        A race lap's kind (engine/race/race_validate.cpp), as the race plans, the full-race
        solve and the maps of race requests (RaceMaps) name it.
      enum: [normal, in_lap, out_lap, safety_car, overtake]
    LapRequest:
      type: object
      description: |
        The body of `pitwall lap` as JSON. Omitted (or null) lap parameters take their nominal
        values: ΔE_f = race fuel x H_lhv / race laps, ΔE_b = 0, m = car + half the race fuel,
        E_b,init = 2 MJ.
      required: [track]
      properties:
        track: {$ref: "#/components/schemas/NameOrId"}
        car:
          description: A name/id, or a whole car document inline.
          default: f1-2021
          oneOf:
            - {$ref: "#/components/schemas/NameOrId"}
            - {$ref: "#/components/schemas/Car"}
        regulations:
          default: f1-2014-2021
          oneOf:
            - {$ref: "#/components/schemas/NameOrId"}
            - {$ref: "#/components/schemas/Regulations"}
        method:
          enum: [nlp, qss]
          default: nlp
          description: "nlp: the minimum-lap-time NLP; qss: full power, unlimited energy (fast)."
        step_m: {type: number, minimum: 0.5, maximum: 50, default: 5, description: Sample spacing along the racing line.}
        fuel_mj:
          description: |
            ΔE_f, the lap's fuel energy in MJ (nlp only); null: the nominal allocation. "free":
            the free-fuel lap, with (36) E_f(S) = ΔE_f dropped and only the fuel-flow limit (27)
            binding; the answer's energy.fuel_mj is what it burns and its
            sensitivities.dt_dfuel_s_per_mj is null.
          oneOf:
            - {type: [number, "null"], exclusiveMinimum: 0, maximum: 500}
            - {const: free}
        battery_mj:
          type: [number, "null"]
          minimum: -100
          maximum: 100
          description: ΔE_b (> 0 charges the store); also within ± the rules' battery window.
        mass_kg:
          type: [number, "null"]
          exclusiveMinimum: 0
          maximum: 5000
          description: Car, driver and fuel; also within [car mass, car mass + tank capacity].
        battery_init_mj:
          type: [number, "null"]
          minimum: 0
          maximum: 100
          description: E_b,init; also within the rules' battery window.
        variant:
          $ref: "#/components/schemas/LapVariant"
          default: nominal
          description: Battery path bounds (40)-(41) and pit-lane variants (nlp only).
        laps:
          type: [integer, "null"]
          minimum: 1
          maximum: 200
          description: Race laps for the nominal fuel; default the track's race distance.
        time_limit_s:
          type: [number, "null"]
          exclusiveMinimum: 0
          maximum: 120
          description: |
            The NLP solver's wall-clock limit per solve (default 30 s; the server's maximum,
            120 s by default). The QSS method is instant and takes none: with "method": "qss"
            no default is added and a given limit is a 400 naming /time_limit_s.
        compare:
          description: A second lap to compare with (Fig. 5); omitted parameters are the main lap's.
          oneOf:
            - {type: "null"}
            - type: object
              properties:
                fuel_mj:
                  description: As the main lap's fuel_mj, "free" included.
                  oneOf:
                    - {type: [number, "null"], exclusiveMinimum: 0, maximum: 500}
                    - {const: free}
                battery_mj: {type: [number, "null"], minimum: -100, maximum: 100}
                mass_kg: {type: [number, "null"], exclusiveMinimum: 0, maximum: 5000}
              additionalProperties: false
        overtake:
          type: boolean
          default: false
          description: |
            A lap with Overtake (2026 B7.2, C5.2.8(ii), C5.2.10): the Overtake deploy curve
            replaces the taper and the per-lap recharge limit rises by the rules'
            overtake_recharge_bonus_j (0.5 MJ). nlp only; a 400 naming /overtake under rules
            without an Overtake curve (mgu_k.overtake_taper). A compare lap has the main lap's.
        trajectory_table: {type: boolean, default: false}
        samples:
          type: integer
          minimum: 0
          maximum: 100000
          default: 200
          description: Trajectories in the answer downsampled to at most this many nodes; 0 = all.
      additionalProperties: false
    LapTrack:
      type: object
      required: [name, length_m, step_m, samples]
      properties:
        name: {type: string}
        length_m: {type: number}
        step_m: {type: number}
        samples: {type: integer}
    LapEnergy:
      type: object
      required: [fuel_mj, es_to_k_mj, k_to_es_mj, mgu_h_mj, battery_delta_mj]
      properties:
        fuel_mj: {type: number}
        fuel_kg: {type: number}
        es_to_k_mj: {type: number}
        k_to_es_mj: {type: number}
        mgu_h_mj: {type: number}
        aux_mj: {type: number}
        battery_delta_mj: {type: number}
    LapSensitivities:
      type: object
      description: ∂t/∂ΔE_f, ∂t/∂ΔE_b, ∂t/∂m from the solver's multipliers.
      required: [dt_dfuel_s_per_mj, dt_dbattery_s_per_mj, dt_dmass_s_per_kg]
      properties:
        dt_dfuel_s_per_mj:
          type: [number, "null"]
          description: 'null for the free-fuel lap (fuel_mj "free"), which has no allocation.'
        dt_dbattery_s_per_mj: {type: number}
        dt_dmass_s_per_kg: {type: number}
    NumberArray:
      type: array
      items: {type: number}
    LapTrajectory:
      type: object
      description: |
        Per node (SI), downsampled to `samples`. With "trajectory_table": true also in the
        trajectory table's units: v_kph, and for the nlp lap p_f_kw, p_e_kw, p_k_kw, p_h_kw,
        p_b_kw, e_f_mj, e_b_mj, p_brake_front_kw, p_brake_rear_kw.
      required: [s_m, t_s, v_mps]
      properties:
        s_m: {$ref: "#/components/schemas/NumberArray"}
        t_s: {$ref: "#/components/schemas/NumberArray"}
        v_mps: {$ref: "#/components/schemas/NumberArray"}
        p_f_w: {$ref: "#/components/schemas/NumberArray"}
        p_e_w: {$ref: "#/components/schemas/NumberArray"}
        p_k_w: {$ref: "#/components/schemas/NumberArray"}
        p_h_w: {$ref: "#/components/schemas/NumberArray"}
        p_b_w: {$ref: "#/components/schemas/NumberArray"}
        e_f_j: {$ref: "#/components/schemas/NumberArray"}
        e_b_j: {$ref: "#/components/schemas/NumberArray"}
        p_brake_front_w: {$ref: "#/components/schemas/NumberArray"}
        p_brake_rear_w: {$ref: "#/components/schemas/NumberArray"}
        p_brake_w: {$ref: "#/components/schemas/NumberArray"}
        r_wg: {$ref: "#/components/schemas/NumberArray"}
        brake_balance_slack_w: {$ref: "#/components/schemas/NumberArray"}
        grip_traction: {$ref: "#/components/schemas/NumberArray"}
        grip_braking: {$ref: "#/components/schemas/NumberArray"}
      additionalProperties: {$ref: "#/components/schemas/NumberArray"}
    LapCorner:
      type: object
      required: [number, s_m, v_kph]
      properties:
        number: {type: integer, minimum: 1}
        s_m: {type: number}
        v_mps: {type: number}
        v_kph: {type: number}
    LapDocument:
      description: What `pitwall lap --format json` prints (nlp or qss).
      oneOf:
        - $ref: "#/components/schemas/NlpLapDocument"
        - $ref: "#/components/schemas/QssLapDocument"
    NlpLapDocument:
      type: object
      required: [method, track, car, regulations, variant, parameters, converged, status,
                 lap_time_s, energy, sensitivities, diagnostics, trajectory]
      properties:
        method: {const: nlp}
        track: {$ref: "#/components/schemas/LapTrack"}
        car: {type: string}
        regulations: {type: string}
        variant: {$ref: "#/components/schemas/LapVariant"}
        parameters:
          type: object
          required: [fuel_mj, battery_mj, mass_kg, battery_init_mj]
          properties:
            fuel_mj:
              description: The allocation ΔE_f in MJ, or "free" for the free-fuel lap.
              oneOf:
                - {type: number}
                - {const: free}
            battery_mj: {type: number}
            mass_kg: {type: number}
            battery_init_mj: {type: number}
            overtake: {type: boolean, description: A lap with Overtake (the request's overtake).}
            sources:
              type: object
              additionalProperties: {enum: [nominal, requested, lap]}
        nominal:
          type: object
          properties:
            race_laps: {type: integer}
            race_fuel_kg: {type: number}
            fuel_mj: {type: number}
            battery_mj: {type: number}
            mass_kg: {type: number}
            battery_init_mj: {type: number}
        converged: {type: boolean}
        status: {type: string, description: "optimal, acceptable, or the solver's failure status"}
        reason: {type: string}
        warnings: {type: array, items: {type: string}}
        lap_time_s: {type: [number, "null"], description: null unless converged.}
        top_speed_kph: {type: number}
        average_speed_kph: {type: number}
        lift_and_coast_m: {type: number}
        full_power_m:
          type: [number, "null"]
          description: Distance at full fuel power (P_f >= 99 % of the fuel-flow limit).
        full_power_harvest_m:
          type: [number, "null"]
          description: >-
            Of full_power_m, the distance with the MGU-K harvesting (2026: "superclipping").
        energy: {$ref: "#/components/schemas/LapEnergy"}
        sensitivities:
          oneOf:
            - {type: "null"}
            - {$ref: "#/components/schemas/LapSensitivities"}
        diagnostics:
          type: object
          required: [iterations, wall_time_s]
          properties:
            iterations: {type: integer}
            wall_time_s: {type: number, description: "The whole solve: setup, initial guess, Ipopt, post-processing."}
            ipopt_time_s: {type: number, description: Inside Ipopt.}
            evaluation_time_s: {type: number, description: Inside the problem's function and derivative callbacks.}
            variables: {type: integer}
            constraints: {type: integer}
            warm_started: {type: boolean}
            max_constraint_violation: {type: number, description: "Ipopt's unscaled constraint violation at the solution."}
            complementarity_max_w: {type: number, description: "Max over nodes of min(P_brk,f + P_brk,r, eps), the brake complementarity (54), W."}
            mgu_k_split_max_w: {type: number, description: "Max over nodes of min(P_k+, -P_k-), W: 0 when the MGU-K never drives and harvests at once."}
            penalty_s: {type: number, description: The relaxation penalties in the objective.}
            fuel_residual_j:
              type: [number, "null"]
              description: 'Burned minus allocated fuel, J; null for the free-fuel lap.'
            battery_residual_j: {type: number, description: Battery delta minus the allocation ΔE_b.}
            max_grip_usage: {type: number, description: "The largest grip usage over nodes and intervals (1: at the friction limit)."}
        corners:
          type: array
          items: {$ref: "#/components/schemas/LapCorner"}
        trajectory: {$ref: "#/components/schemas/LapTrajectory"}
        compare: {type: object, description: The compare lap (same summary keys) and delta_lap_time_s.}
        notes: {type: array, items: {type: string}}
    QssLapDocument:
      type: object
      required: [method, track, car, regulations, mass_kg, lap_time_s, trajectory]
      properties:
        method: {const: qss}
        track: {$ref: "#/components/schemas/LapTrack"}
        car: {type: string}
        regulations: {type: string}
        mass_kg: {type: number}
        lap_time_s: {type: number}
        top_speed_mps: {type: number}
        top_speed_kph: {type: number}
        min_corner_speed_kph: {type: [number, "null"], description: The slowest apex; null on a lap without one.}
        average_speed_kph: {type: number}
        fuel_mj: {type: number}
        fuel_kg: {type: number}
        es_to_k_mj: {type: number}
        k_to_es_mj: {type: number}
        mgu_h_mj: {type: number}
        battery_delta_mj: {type: number}
        limits: {type: object}
        corners:
          type: array
          items: {$ref: "#/components/schemas/LapCorner"}
        trajectory: {$ref: "#/components/schemas/LapTrajectory"}
        notes: {type: array, items: {type: string}}
    LapObject:
      example:
        {
         "created_at": "2026-12-13T18:02:24.719Z",
         "id": "13faf96fdf85b97987f2f05d87aa4e5497c3ec502a820ddea32c33fe77b9da01",
         "inputs_hash": "13faf96fdf85b97987f2f05d87aa4e5497c3ec502a820ddea32c33fe77b9da01",
         "kind": "lap",
         "request": {
          "step_m": 20,
          "time_limit_s": 30.0,
          "track": "bahrain"
         },
         "result": {
          "average_speed_kph": 198.399,
          "car": "f1-2021",
          "converged": true,
          "corners": [
           {
            "number": 1,
            "s_m": 739.369,
            "v_kph": 85.2111,
            "v_mps": 23.6698
           },
           {
            "number": 2,
            "s_m": 839.284,
            "v_kph": 128.684,
            "v_mps": 35.7455
           }
          ],
          "diagnostics": {
           "battery_residual_j": 0.0106628,
           "complementarity_max_w": 0.0249728,
           "constraints": 2148,
           "evaluation_time_s": 0.0565374,
           "fuel_residual_j": 5.96046e-08,
           "ipopt_time_s": 1.04053,
           "iterations": 31,
           "max_constraint_violation": 3.78395e-08,
           "max_grip_usage": 1.0,
           "mgu_k_split_max_w": 0.0100577,
           "penalty_s": 1.04056e-10,
           "variables": 1608,
           "wall_time_s": 1.06721,
           "warm_started": false
          },
          "energy": {
           "aux_mj": 0.145763,
           "battery_delta_mj": 1.06628e-08,
           "es_to_k_mj": 4.0,
           "fuel_kg": 1.92982,
           "fuel_mj": 83.8316,
           "k_to_es_mj": 2.0,
           "mgu_h_mj": 2.32369
          },
          "lap_time_s": 97.1754,
          "lift_and_coast_m": 99.9147,
          "method": "nlp",
          "nominal": {
           "battery_init_mj": 2.0,
           "battery_mj": 0.0,
           "fuel_mj": 83.8316,
           "mass_kg": 807.0,
           "race_fuel_kg": 110.0,
           "race_laps": 57
          },
          "notes": [
           "fuel allocation 83.832 MJ = 110 kg (race fuel allowance) x 43.44 MJ/kg / 57 laps",
           "mass 807 kg = car 752 kg + half of 110 kg (race fuel allowance)"
          ],
          "parameters": {
           "battery_init_mj": 2.0,
           "battery_mj": 0.0,
           "fuel_mj": 83.8316,
           "mass_kg": 807.0,
           "sources": {
            "battery_init_mj": "nominal",
            "battery_mj": "nominal",
            "fuel_mj": "nominal",
            "mass_kg": "nominal"
           }
          },
          "reason": "optimal: lap time 97.17537 s",
          "regulations": "f1-2014-2021",
          "sensitivities": {
           "dt_dbattery_s_per_mj": 0.210577,
           "dt_dfuel_s_per_mj": -0.0812415,
           "dt_dmass_s_per_kg": 0.0183223
          },
          "status": "optimal",
          "top_speed_kph": 276.008,
          "track": {
           "length_m": 5355.43,
           "name": "bahrain",
           "samples": 268,
           "step_m": 19.9829
          },
          "trajectory": {
           "brake_balance_slack_w": [
            612030.0,
            43284.2
           ],
           "e_b_j": [
            2000000.0,
            2755270.0
           ],
           "e_f_j": [
            0.0,
            39868900.0
           ],
           "grip_braking": [
            0.0,
            1.0
           ],
           "grip_traction": [
            0.144593,
            0.966169
           ],
           "p_b_w": [
            127548.0,
            -40810.6
           ],
           "p_brake_front_w": [
            0.0,
            0.00179587
           ],
           "p_brake_rear_w": [
            0.0,
            0.00179587
           ],
           "p_e_w": [
            452030.0,
            36422.3
           ],
           "p_f_w": [
            1206670.0,
            195354.0
           ],
           "p_h_w": [
            -0.422691,
            -9709.06
           ],
           "p_k_w": [
            120000.0,
            -33138.2
           ],
           "r_wg": [
            0.999993,
            8.44908e-07
           ],
           "s_m": [
            0.0,
            2677.71
           ],
           "t_s": [
            0.0,
            50.2744
           ],
           "v_mps": [
            74.1455,
            26.8543
           ]
          },
          "variant": "nominal",
          "warnings": []
         },
         "samples": 3,
         "status": "ready",
         "updated_at": "2026-12-13T18:02:24.719Z"
        }
      allOf:
        - {$ref: "#/components/schemas/StoredObject"}
        - properties:
            kind: {const: lap}
            request: {type: object, description: The lap request after defaults (without `samples`).}
            result: {$ref: "#/components/schemas/LapDocument"}
            samples: {type: integer, minimum: 0, description: The downsampling applied to this answer.}

    # ---- Maps ----------------------------------------------------------------------------
    Grid:
      type: object
      description: |
        An inline map grid (api/map_grid.hpp): two data sets, each axis a list of numbers or
        ranges {from, to, count}; at most 200 000 points.
      required: [nominal, battery]
      properties:
        name: {type: string, minLength: 1, maxLength: 64, pattern: "^[a-z0-9._-]{1,64}$"}
        description: {type: string, maxLength: 4194304}
        nominal_fuel_mj: {type: number, exclusiveMinimum: 0}
        nominal:
          type: object
          required: [fuel_mj, battery_delta_mj, mass_kg]
          properties:
            fuel_mj: {$ref: "#/components/schemas/GridAxis"}
            battery_delta_mj: {$ref: "#/components/schemas/GridAxis"}
            mass_kg: {$ref: "#/components/schemas/GridAxis"}
        battery:
          type: object
          required: [fuel_mj, battery_delta_mj, mass_kg, battery_init_mj]
          properties:
            fuel_mj: {$ref: "#/components/schemas/GridAxis"}
            battery_delta_mj: {$ref: "#/components/schemas/GridAxis"}
            mass_kg: {$ref: "#/components/schemas/GridAxis"}
            battery_init_mj: {$ref: "#/components/schemas/GridAxis"}
    GridAxis:
      type: array
      description: |
        Numbers and ranges {from, to, count}: count values from `from` to `to` (> from), both
        included, so at least 2 (engine/map/grid_limits.hpp); an axis held at one value is that
        number alone, e.g. [83.83].
      maxItems: 10000
      minItems: 1
      items:
        oneOf:
          - {type: number}
          - type: object
            required: [from, to, count]
            properties:
              from: {type: number}
              to: {type: number}
              count: {type: integer, minimum: 2, maximum: 10000}
            additionalProperties: false
    MapRequest:
      type: object
      description: Every member optional (the defaults shown).
      properties:
        track: {$ref: "#/components/schemas/NameOrId", default: bahrain}
        car: {$ref: "#/components/schemas/NameOrId", default: f1-2021}
        regulations: {$ref: "#/components/schemas/NameOrId", default: f1-2014-2021}
        grid:
          description: "A built-in grid name (default, paper, pit), a stored grid's id, or a grid inline. Omitted: default for nominal maps, pit for in-lap and out-lap maps."
          oneOf:
            - {$ref: "#/components/schemas/NameOrId"}
            - {$ref: "#/components/schemas/Grid"}
        variant: {$ref: "#/components/schemas/MapVariant", default: nominal}
        step_m: {type: number, minimum: 0.5, maximum: 50, default: 5}
        adaptive:
          description: >-
            Build the map adaptively (`pitwall map build --adaptive`) instead of on the grid,
            whose box (each axis from its least to its largest value) bounds the points chosen.
            Omitted or null: a grid build.
          oneOf:
            - {type: "null"}
            - {$ref: "#/components/schemas/AdaptiveMapBuild"}
      additionalProperties: false
    AdaptiveMapBuild:
      type: object
      description: >-
        The options of an adaptive map build, those of `pitwall map build --adaptive`, each
        optional with the CLI's default. The loop solves a space-filling initial design, then
        round by round where a committee of fits disagrees, until the committee's estimated
        held-out error is at most target_rmse_s or max_solves points were chosen (failed solves
        count); then the map is fitted on them and, unless validation_grid is null, it and the
        grid map of the same inputs are measured on the validation grid's points (built, and
        kept, like any grid build).
      properties:
        target_rmse_s:
          type: number
          exclusiveMinimum: 0
          maximum: 10
          default: 0.03
          description: Stop once the estimated held-out rmse is at most this many seconds.
        max_solves:
          type: integer
          minimum: 1
          maximum: 100000
          default: 420
          description: Solve at most this many points.
        validation_grid:
          type: [string, "null"]
          minLength: 1
          pattern: "^[A-Za-z0-9._-]{1,100}$"
          default: validation
          description: >-
            A built-in grid both maps are measured on; null (or "none") for no validation.
      additionalProperties: false
      example: {target_rmse_s: 0.03, max_solves: 420, validation_grid: validation}
    AdaptiveMapBuildReport:
      type: object
      description: >-
        An adaptive build's report: what `pitwall map build --adaptive --format json` prints,
        without the server's file paths (its database, the map's file).
      required: [map_id, adaptive, solves_used, rounds, stop, stop_reason, per_round]
      properties:
        map_id: {$ref: "#/components/schemas/Hash"}
        adaptive: {const: true}
        box_grid: {type: string, description: The grid whose box the points were chosen in.}
        variant: {$ref: "#/components/schemas/MapVariant"}
        target_rmse_s: {type: number}
        max_solves: {type: integer}
        solves_used: {type: integer, minimum: 0, description: "Points chosen (failed ones too)."}
        solves_resumed: {type: integer, minimum: 0, description: "Of them, read back from the build database."}
        solves_this_run: {type: integer, minimum: 0}
        solves_failed: {type: integer, minimum: 0}
        rounds: {type: integer, minimum: 0}
        stop: {enum: [target_reached, budget_spent, candidates_exhausted, cancelled]}
        stop_reason: {type: string}
        estimated_rmse_s: {type: number, minimum: 0}
        fit_time_s: {type: number, minimum: 0}
        sampling_wall_time_s: {type: number, minimum: 0}
        wall_time_s: {type: number, minimum: 0}
        complete: {type: boolean}
        cancelled: {type: boolean}
        per_round:
          type: array
          description: One row per round (0 is the initial design), after its committee's fit.
          items:
            type: object
            properties:
              round: {type: integer, minimum: 0}
              solves: {type: integer, minimum: 0}
              new_points: {type: integer, minimum: 0}
              ok_points: {type: integer, minimum: 0}
              rmse_nominal_s: {type: number, minimum: 0}
              rmse_full_s: {type: number, minimum: 0}
              estimate_s: {type: number, minimum: 0}
              fit_time_s: {type: number, minimum: 0}
              select_time_s: {type: number, minimum: 0}
        map: {type: object, description: "The fit's report (`pitwall map fit`)."}
        validation:
          type: [object, "null"]
          description: >-
            Both maps' errors on the validation grid's points (absent without a validation grid;
            null when its build was stopped). `grid` is null when no grid map of these inputs
            is stored.
          properties:
            grid: {type: [object, "string", "null"]}
            points: {type: integer, minimum: 0}
            solved_laps: {type: integer, minimum: 0}
            adaptive: {type: object}
    Range2:
      type: array
      description: "[min, max]"
      minItems: 2
      maxItems: 2
      items: {type: number}
    MapSummary:
      type: object
      description: What `pitwall map show --format json` prints (without the server's file path).
      required: [map_id, metrics, ranges, points, provenance]
      properties:
        map_id: {$ref: "#/components/schemas/Hash"}
        metrics:
          type: object
          required: [rmse_nominal_s, rmse_full_s]
          properties:
            rmse_nominal_s: {type: number, minimum: 0}
            max_abs_nominal_s: {type: number, minimum: 0}
            rmse_battery_s: {type: number, minimum: 0}
            max_abs_battery_s: {type: number, minimum: 0}
            rmse_full_s: {type: number, minimum: 0}
            max_abs_full_s: {type: number, minimum: 0}
            train_rmse_nominal_s: {type: number, minimum: 0}
            mean_lap_time_s: {type: number}
            battery_conservative_fraction: {type: number, minimum: 0, maximum: 1}
            far_rising_min_margin_s:
              type: number
              description: >-
                Least T_nom - floor over the far rising points, which the fit holds at or above
                their floor (kink lap time + far_rising_cap_s, or a map build's lower bound if
                lower) instead of fitting them; 0 when there are none (docs/maps.md).
        battery_correction:
          enum: [paper, network, none]
          description: >-
            The form of the battery-limit correction's zeta (docs/maps.md, "Battery
            correction"): the paper's zeta(dE_b) (eq. 61), a network zeta(dE_f, dE_b, E_b,init),
            or none (no correction enabled).
        ranges:
          type: object
          required: [fuel_mj, battery_delta_mj, mass_kg, battery_init_mj]
          properties:
            fuel_mj: {$ref: "#/components/schemas/Range2"}
            battery_delta_mj: {$ref: "#/components/schemas/Range2"}
            mass_kg: {$ref: "#/components/schemas/Range2"}
            battery_init_mj: {$ref: "#/components/schemas/Range2"}
        points:
          type: object
          properties:
            nominal: {type: integer, minimum: 0}
            battery: {type: integer, minimum: 0}
            excluded: {type: integer, minimum: 0}
            far_rising:
              type: integer
              minimum: 0
              description: >-
                Nominal points more than far_rising_cap_s above their line's kink on the rising
                branch, and lower bounds a map build stored instead of solving (status
                far_rising_bound): held at or above their floor, not fitted.
        provenance:
          type: object
          description: What the map was computed from (hashes of track, car, rules, grid; solver).
          properties:
            map_id: {$ref: "#/components/schemas/Hash"}
            inputs_hash: {$ref: "#/components/schemas/Hash"}
            track: {$ref: "#/components/schemas/NamedHash"}
            car: {$ref: "#/components/schemas/NamedHash"}
            regulations: {$ref: "#/components/schemas/NamedHash"}
            grid: {$ref: "#/components/schemas/NamedHash"}
            variant: {$ref: "#/components/schemas/MapVariant"}
            step_m: {type: number}
            software: {type: string}
            solver:
              type: string
              description: >-
                The lap solver revision that solved the map's points ("sha256:" and 64 hex digits,
                engine/revision/lap_solver_revision.hpp; "unrecorded" or a name for maps built
                before revisions were recorded). Not part of the map id (docs/maps.md, "Shipped
                maps and staleness").
        solver_revision:
          type: object
          description: >-
            provenance.solver against this build's lap solver revision. A difference is not an
            error: any edit of the solver's sources changes the revision; re-solving the map's
            points tells whether its lap times still hold (docs/maps.md).
          required: [map, this_build, same]
          properties:
            map: {type: string}
            this_build: {type: string}
            same: {type: boolean}
    NamedHash:
      type: object
      required: [name, hash]
      properties:
        name: {type: string}
        hash: {type: string}
    MapResult:
      oneOf:
        - type: object
          description: A ready map (built by a job here, or found built before).
          required: [map, download_url]
          properties:
            map: {$ref: "#/components/schemas/MapSummary"}
            download_url: {type: string}
            build:
              description: >-
                The map build's report (points, failures, time); an adaptive build's is the
                adaptive report, whose `map` is the fit's.
              anyOf:
                - {$ref: "#/components/schemas/AdaptiveMapBuildReport"}
                - {type: object}
            fit: {type: object, description: "The fit's report (`pitwall map fit`); not for adaptive builds."}
        - type: object
          description: A map being built.
          required: [job_id]
          properties:
            job_id: {$ref: "#/components/schemas/Hash"}
            progress:
              type: object
              description: An adaptive build's last progress (the job's detail).
    MapObject:
      example:
        {
         "created_at": "2026-12-13T18:02:25.771Z",
         "id": "9e262a6ad3ea020f206c63eb8fa7672a3687ee23662f0070567875690c9aad37",
         "inputs_hash": "9e262a6ad3ea020f206c63eb8fa7672a3687ee23662f0070567875690c9aad37",
         "kind": "map",
         "request": {
          "track": "bahrain"
         },
         "result": {
          "download_url": "/v1/maps/9e262a6ad3ea020f206c63eb8fa7672a3687ee23662f0070567875690c9aad37/download",
          "map": {
           "map_id": "9e262a6ad3ea020f206c63eb8fa7672a3687ee23662f0070567875690c9aad37",
           "metrics": {
            "battery_conservative_fraction": 1.0,
            "max_abs_battery_s": 0.00662116,
            "max_abs_full_s": 0.00827127,
            "max_abs_nominal_s": 0.00827127,
            "mean_lap_time_s": 95.6873,
            "rmse_battery_s": 0.0028034,
            "rmse_full_s": 0.00245184,
            "rmse_nominal_s": 0.00232366,
            "train_rmse_nominal_s": 0.0019575
           },
           "points": {
            "battery": 220,
            "excluded": 0,
            "nominal": 665
           },
           "provenance": {
            "car": {
             "hash": "6b6205b1f75122de034e17d2230bd22962f365de83e0f797fc4bea09ce457715",
             "name": "f1-2021"
            },
            "grid": {
             "hash": "9ca2595d66e18a6619b9658e45564d7283d9f30ce64e8f431ab768e5da8f6b78",
             "name": "default"
            },
            "inputs_hash": "9e262a6ad3ea020f206c63eb8fa7672a3687ee23662f0070567875690c9aad37",
            "map_id": "9e262a6ad3ea020f206c63eb8fa7672a3687ee23662f0070567875690c9aad37",
            "regulations": {
             "hash": "830534b76ed435526cfa0dfe30cc2aee330369f5e9acc95b303c4ebf3af42986",
             "name": "f1-2014-2021"
            },
            "step_m": 5.0,
            "track": {
             "hash": "fe7c89fb12fe6996baf2d22154f578f371492a2b9e2560987305700e5afedec0",
             "name": "bahrain"
            },
            "variant": "nominal"
           },
           "ranges": {
            "battery_delta_mj": [
             -2.0,
             2.0
            ],
            "battery_init_mj": [
             0.0,
             4.0
            ],
            "fuel_mj": [
             67.0653,
             92.2147
            ],
            "mass_kg": [
             752.0,
             862.0
            ]
           }
          }
         },
         "status": "ready",
         "updated_at": "2026-12-13T18:02:25.771Z"
        }
      allOf:
        - {$ref: "#/components/schemas/StoredObject"}
        - properties:
            kind: {const: map}
            request: {$ref: "#/components/schemas/MapRequest"}
            result: {$ref: "#/components/schemas/MapResult"}
    CarFitRequest:
      type: object
      required: [track, laps]
      additionalProperties: false
      properties:
        track: {type: string, maxLength: 64, description: A built-in track (GET /v1/tracks).}
        car: {type: string, maxLength: 64, default: f1-2021, description: "The start car, built-in."}
        regulations: {type: string, maxLength: 64, default: f1-2014-2021}
        laps:
          type: array
          minItems: 1
          maxItems: 8
          items:
            type: object
            required: [telemetry_csv, mass_kg, battery_mj, battery_init_mj]
            additionalProperties: false
            properties:
              name: {type: string, maxLength: 4194304, description: The lap's name in the report and provenance.}
              telemetry_csv:
                type: string
                maxLength: 4194304
                description: A FastF1 get_telemetry() CSV (Time, Distance, Speed columns).
              mass_kg: {type: number, exclusiveMinimum: 0, maximum: 5000, description: "Car, driver and fuel during the lap; also within the car's mass and tank."}
              battery_mj: {type: number, minimum: -100, maximum: 100, description: Delta E_b of the lap (< 0 discharges); also within ± the rules' battery window.}
              battery_init_mj: {type: number, minimum: 0, maximum: 100, description: E_b at the lap's start; also within the rules' battery window.}
              overtake: {type: boolean, default: false, description: "A lap with Overtake (2026 C5.2.8(ii), C5.2.10); rules with an Overtake curve only."}
        straight_mode_zones: {type: string, maxLength: 64, description: "A built-in track whose active-aero zones (2026 B7.1) are mapped onto the line by lap fraction (a racing line has none)."}
        fit:
          type: array
          maxItems: 10000
          minItems: 1
          items:
            enum: [c1, c2, c3, d1_traction, d2_traction, d3_traction, d1_braking, d2_braking,
                   d3_braking, cd0, eta_e, k_bb_tot]
        name: {type: string, minLength: 1, maxLength: 64, pattern: "^[a-z0-9._-]{1,64}$", description: "The fitted car's name (default: <car>-fit)."}
        step_m: {type: number, minimum: 0.5, maximum: 50, default: 5}
        nlp: {type: boolean, default: true, description: "false: refine on the QSS lap only."}
        time_limit_s: {type: number, exclusiveMinimum: 0, maximum: 3600}
    CarFitResult:
      type: object
      description: |
        The car fit report (api/car_fit_use_case.hpp): the fitted car (data/cars format with
        its provenance), the parameters (start, step 1, fitted, standard error), alignment,
        stages, metrics and per lap the comparison of start and fitted car with the measured
        lap. Pending: {job_id, progress}; failed: {job_id, error, report}.
      properties:
        kind: {const: car_fit}
        converged: {type: boolean}
        status: {enum: [converged, not_converged, lap_failed, invalid_input]}
        reason: {type: string}
        car: {type: [object, "null"]}
        parameters:
          type: array
          items:
            type: object
            description: One fitted parameter of the car.
            required: [name, start, step1, fitted, std_error]
            properties:
              name: {type: string}
              start: {type: number, description: The start car's value.}
              step1: {type: number, description: The value after the first fitting step.}
              fitted: {type: number}
              std_error: {type: [number, "null"], description: null where it cannot be estimated.}
        laps:
          type: array
          items:
            type: object
            description: >-
              One measured lap: `lap` (from 1), `name`, `conditions`, and `start` and `fitted`,
              how the start and the fitted car drive it against the measurement.
        job_id: {type: string}
        progress: {type: object}
        error: {}
        report: {type: object}
    CarFitObject:
      example:
        {
         "created_at": "2026-12-22T15:02:58.375Z",
         "id": "889b582990d1f6befd2d51dce4224fa37651c34c092aac1fa52ea57ac8cff8d5",
         "inputs_hash": "889b582990d1f6befd2d51dce4224fa37651c34c092aac1fa52ea57ac8cff8d5",
         "kind": "car_fit",
         "request": {"track": "bahrain", "nlp": false, "laps": [{"name": "lap56",
                     "telemetry_csv": "...", "mass_kg": 760, "battery_mj": -2,
                     "battery_init_mj": 4}]},
         "result": {"job_id": "da8483ddd32f0aff181a785bedce8432",
                    "progress": {"stage": "qss", "iteration": 10, "cost": 3065.41}},
         "status": "pending",
         "updated_at": "2026-12-22T15:02:59.636Z"
        }
      allOf:
        - {$ref: "#/components/schemas/StoredObject"}
        - properties:
            kind: {const: car_fit}
            request: {$ref: "#/components/schemas/CarFitRequest"}
            result: {$ref: "#/components/schemas/CarFitResult"}
    MapArtifact:
      type: object
      description: The map artifact (api/map_json.hpp), the file `pitwall map fit` writes.
      required: [format, format_version, ranges, nominal, battery, metrics]
      properties:
        format: {const: pitwall-lap-time-map}
        format_version: {type: integer, minimum: 1}
        inputs: {}
        ranges:
          type: object
          properties:
            fuel_j: {$ref: "#/components/schemas/MinMax"}
            battery_delta_j: {$ref: "#/components/schemas/MinMax"}
            mass_kg: {$ref: "#/components/schemas/MinMax"}
            battery_init_j: {$ref: "#/components/schemas/MinMax"}
        nominal: {type: object}
        battery: {type: object}
        metrics: {type: object}
        provenance: {type: object}
    MinMax:
      type: object
      required: [min, max]
      properties:
        min: {type: number}
        max: {type: number}
    MapEvalRequest:
      type: object
      required: [points]
      properties:
        points:
          type: array
          minItems: 1
          maxItems: 10000
          items:
            type: object
            required: [fuel_mj, battery_mj, mass_kg, battery_init_mj]
            properties:
              fuel_mj: {type: number, exclusiveMinimum: 0, maximum: 500}
              battery_mj: {type: number, minimum: -100, maximum: 100}
              mass_kg: {type: number, exclusiveMinimum: 0, maximum: 5000}
              battery_init_mj: {type: number, minimum: 0, maximum: 100}
            additionalProperties: false
        derivatives: {type: boolean, default: false, description: Gradient and Hessian of every piece.}
      additionalProperties: false
    MapEvalDocument:
      example:
        {
         "map_id": "9e262a6ad3ea020f206c63eb8fa7672a3687ee23662f0070567875690c9aad37",
         "points": [
          {
           "battery_correction_s": 0.0,
           "battery_delta_mj": 0.0,
           "battery_init_mj": 2.0,
           "fuel_mj": 83.8,
           "in_range": true,
           "lap_time_s": 94.1948,
           "mass_kg": 807.0,
           "nominal_s": 94.1948,
           "out_of_range": []
          }
         ]
        }
      type: object
      required: [map_id, points]
      properties:
        map_id: {$ref: "#/components/schemas/Hash"}
        points:
          type: array
          items:
            type: object
            required: [fuel_mj, battery_delta_mj, mass_kg, battery_init_mj, lap_time_s, in_range]
            properties:
              fuel_mj: {type: number}
              battery_delta_mj: {type: number}
              mass_kg: {type: number}
              battery_init_mj: {type: number}
              lap_time_s: {type: number}
              nominal_s: {type: number}
              battery_correction_s: {type: number}
              in_range: {type: boolean}
              out_of_range: {}
              inputs: {type: array, items: {type: string}}
              pieces: {type: object}

    # ---- Race ----------------------------------------------------------------------------
    RaceMaps:
      type: object
      description: Map ids per lap kind; omitted ones are looked up by the request's inputs.
      properties:
        normal: {$ref: "#/components/schemas/NameOrId"}
        in_lap: {$ref: "#/components/schemas/NameOrId"}
        out_lap: {$ref: "#/components/schemas/NameOrId"}
        safety_car: {$ref: "#/components/schemas/NameOrId"}
        overtake:
          $ref: "#/components/schemas/NameOrId"
          description: The map of laps with Overtake (2026; map variant overtake).
      additionalProperties: false
    RaceBase:
      type: object
      description: The race definition every race request shares; every member optional.
      properties:
        track: {$ref: "#/components/schemas/NameOrId", default: bahrain}
        car: {$ref: "#/components/schemas/NameOrId", default: f1-2021}
        regulations: {$ref: "#/components/schemas/NameOrId", default: f1-2014-2021}
        grid: {$ref: "#/components/schemas/NameOrId", description: "For looking maps up by their inputs. Omitted: default for normal laps, pit for in-laps and out-laps."}
        step_m: {type: number, minimum: 0.5, maximum: 50, default: 5, description: For looking maps up by their inputs.}
        laps: {type: integer, minimum: 1, maximum: 200, description: "N; default the track's race distance (57 at Bahrain)."}
        fuel_kg:
          type: number
          minimum: 0
          maximum: 1000
          description: The fuel load m_f; default the race allowance (or the tank); at most that.
        battery_init_mj: {type: number, minimum: 0, maximum: 1000, description: E_b at the start; default the full window (8).}
        final_battery_min_mj: {type: number, minimum: 0, maximum: 1000, default: 0, description: (9)}
        final_fuel_min_kg: {type: number, minimum: 0, maximum: 1000, default: 0, description: Fuel reserve at the flag (6).}
        maps: {$ref: "#/components/schemas/RaceMaps"}
    PitLaps:
      type: array
      maxItems: 10000
      description: In-laps (a stop at the end of each); needs in-lap and out-lap maps.
      items: {type: integer, minimum: 1, maximum: 200}
    DirectRaceRequest:
      allOf:
        - {$ref: "#/components/schemas/RaceBase"}
      properties:
        direct_step_m: {type: number, exclusiveMinimum: 0.5, maximum: 50, description: "The full-race NLP's grid step; default the map's (on which Problem 1's laps are re-solved)."}
        time_limit_s: {type: number, exclusiveMinimum: 0, maximum: 86400, default: 3600, description: Wall-clock limit of each of the full-race NLP's solves.}
        post_evaluate: {type: boolean, default: false, description: "Re-solve Problem 1's plan lap by lap with the lap solver."}
        mass_model: {enum: [continuous, lap-start], default: continuous, description: "The mass burning off as the car goes, or held at each lap's start mass as the maps take it."}
        pit_laps: {$ref: "#/components/schemas/PitLaps"}
      unevaluatedProperties: false
    DirectRaceResult:
      type: object
      description: |
        The report (api/race_direct_use_case.hpp): the race (track, car, regulations, laps,
        fuel load, maps), `direct` (status, race_time_s, step_m, nodes, variables, constraints,
        nlp_iterations, mass_iterations, mass_residual_kg, wall_time_s, laps [{lap, lap_time_s,
        fuel_mj, battery_mj, battery_start_mj, mass_kg, es_to_k_mj, k_to_es_mj}]), `problem1`
        (the plan on the maps), `problem1_resolved` (its laps re-solved, or null) and
        `comparison` (race times and per-lap differences). Pending: {job_id, progress}; failed:
        {job_id, error, report}.
      properties:
        direct: {type: object}
        problem1: {type: object}
        problem1_resolved: {type: [object, "null"]}
        comparison: {type: object}
        ok: {type: boolean}
        failure: {type: string}
        job_id: {type: string}
        progress: {type: object}
        error: {}
        report: {type: object}
    DirectRaceObject:
      allOf:
        - {$ref: "#/components/schemas/StoredObject"}
        - properties:
            kind: {const: race_direct}
            request: {$ref: "#/components/schemas/DirectRaceRequest"}
            result: {$ref: "#/components/schemas/DirectRaceResult"}
    PlanRequest:
      allOf:
        - {$ref: "#/components/schemas/RaceBase"}
      properties:
        pit_laps: {$ref: "#/components/schemas/PitLaps"}
        post_evaluate: {type: boolean, default: false, description: Re-solve the planned laps with the lap solver (a job).}
        heuristic:
          enum: [equal-split, hold-mid-window]
          description: >-
            The heuristic's battery rule (docs/strategy.md); absent: the rules' (equal-split,
            eq. (69), under rules with a per-lap deploy limit; hold-mid-window without one).
      unevaluatedProperties: false
    SweepRequest:
      allOf:
        - {$ref: "#/components/schemas/RaceBase"}
      properties:
        pit_laps: {$ref: "#/components/schemas/PitLaps"}
        from_kg: {type: number, minimum: 0, maximum: 1000, description: "Default: the least fuel load that finishes, rounded up to 0.1 kg."}
        to_kg: {type: number, minimum: 0, maximum: 1000, description: Default the fuel load limit.}
        points: {type: integer, minimum: 2, maximum: 201, default: 21}
        refine: {type: boolean, default: true}
        refine_tolerance_kg: {type: number, minimum: 0.001, maximum: 10, default: 0.1}
      unevaluatedProperties: false
    RaceEvents:
      type: object
      description: Events known so far; energies in MJ.
      properties:
        pit_stops:
          type: array
          maxItems: 10000
          items:
            type: object
            required: [in_lap]
            properties:
              in_lap: {type: integer, minimum: 1, maximum: 200}
            additionalProperties: false
        safety_cars:
          type: array
          maxItems: 10000
          items:
            type: object
            required: [first_lap, last_lap]
            properties:
              first_lap: {type: integer, minimum: 1, maximum: 200}
              last_lap: {type: integer, minimum: 1, maximum: 200}
            additionalProperties: false
        overtakes:
          type: array
          maxItems: 10000
          description: >-
            Laps with Overtake (2026 C5.2.8(ii), C5.2.10: the Overtake curve and the recharge
            bonus), on the overtake map.
          items:
            type: object
            required: [first_lap, last_lap]
            properties:
              first_lap: {type: integer, minimum: 1, maximum: 200}
              last_lap: {type: integer, minimum: 1, maximum: 200}
            additionalProperties: false
        forced:
          type: array
          maxItems: 10000
          description: Allocations the driver was told to use on a lap (fuel_mj, battery_mj or both).
          items:
            type: object
            required: [lap]
            anyOf:
              - required: [fuel_mj]
              - required: [battery_mj]
            properties:
              lap: {type: integer, minimum: 1, maximum: 200}
              fuel_mj: {type: number, minimum: 0, maximum: 1000}
              battery_mj: {type: number, minimum: -1000, maximum: 1000}
            additionalProperties: false
      additionalProperties: false

    RaceEventsDocument:
      type: object
      description: The events as a result document echoes them (an omitted energy is null).
      properties:
        pit_stops:
          type: array
          items:
            type: object
            required: [in_lap]
            properties:
              in_lap: {type: integer}
        safety_cars:
          type: array
          items:
            type: object
            required: [first_lap, last_lap]
            properties:
              first_lap: {type: integer}
              last_lap: {type: integer}
        overtakes:
          type: array
          items:
            type: object
            required: [first_lap, last_lap]
            properties:
              first_lap: {type: integer}
              last_lap: {type: integer}
        forced:
          type: array
          items:
            type: object
            required: [lap]
            properties:
              lap: {type: integer}
              fuel_mj: {type: [number, "null"]}
              battery_mj: {type: [number, "null"]}
    RaceHeader:
      type: object
      description: |
        The resolved race every race document starts with (api/race_setup.cpp): inputs, the
        fuel load and its source, the car's figures and the maps used (by id and how found).
      required: [track, car, regulations, laps, battery_init_mj, maps]
      properties:
        track: {type: string}
        car: {type: string}
        regulations: {type: string}
        laps: {type: integer, minimum: 1, maximum: 200}
        fuel_load_kg: {type: number, minimum: 0, description: Not in a sweep (it varies).}
        fuel_load_source: {type: string}
        fuel_load_max_kg: {type: number}
        car_mass_kg: {type: number}
        h_lhv_mj_per_kg: {type: number}
        battery_window_mj: {type: number}
        battery_init_mj: {type: number}
        final_battery_min_mj: {type: number}
        final_fuel_min_kg: {type: number}
        maps:
          type: object
          description: Per lap kind (normal, in_lap, out_lap, safety_car, overtake).
          additionalProperties:
            type: object
            required: [map_id, variant, found_by]
            properties:
              map_id: {$ref: "#/components/schemas/Hash"}
              variant:
                description: >-
                  The map variant the lap kind is planned on (api/race_maps.cpp): a map build's
                  variant, or safety-car for the safety-car laps' map (named by file or id).
                anyOf:
                  - {$ref: "#/components/schemas/MapVariant"}
                  - {const: safety-car}
              found_by: {enum: [file, id, inputs, loaded]}
        ok: {type: boolean}
        failure: {type: string, description: Empty when ok.}
        notes: {type: array, items: {type: string}}
    PlanLap:
      type: object
      required: [lap, kind, fuel_mj, battery_mj, battery_start_mj, mass_kg, lap_time_s]
      properties:
        lap: {type: integer, minimum: 1}
        kind: {$ref: "#/components/schemas/LapKind"}
        fuel_mj: {type: number}
        battery_mj: {type: number}
        battery_start_mj: {type: number}
        fuel_used_start_mj: {type: number}
        mass_kg: {type: number}
        fuel_kg: {type: number}
        lap_time_s: {type: [number, "null"]}
        nominal_s: {type: [number, "null"]}
        battery_correction_s: {type: [number, "null"]}
        forced: {type: boolean}
        in_range: {type: boolean}
    RacePlanDoc:
      type: object
      required: [race_time_s, laps]
      properties:
        race_time_s: {type: [number, "null"]}
        fuel_mj: {type: number}
        fuel_used_end_mj: {type: number}
        battery_end_mj: {type: number}
        mass_end_kg: {type: number}
        fuel_left_kg: {type: number}
        warnings: {type: array, items: {type: string}}
        laps:
          type: array
          items: {$ref: "#/components/schemas/PlanLap"}
        ok: {type: boolean}
        status: {type: string}
        reason: {type: string}
        binding_constraint: {type: string}
        binding_lap: {type: integer}
        minimum_fuel_load_kg: {type: [number, "null"]}
        diagnostics:
          type: object
          properties:
            iterations: {type: integer}
            wall_time_s: {type: number}
            ipopt_time_s: {type: number}
            variables: {type: integer}
            constraints: {type: integer}
            warm_started: {type: boolean}
            objective_s: {type: number}
            dual_infeasibility: {type: number, description: "Ipopt's unscaled KKT measure at the returned point."}
            constraint_violation: {type: number, description: "Ipopt's unscaled KKT measure at the returned point."}
            complementarity: {type: number, description: "Ipopt's unscaled KKT measure at the returned point."}
            epigraph_gap_s: {type: number, minimum: 0, description: "Max over laps of T_nom + ΔT_b - M_i (65)."}
            summary: {type: string, description: "The solve in one line, e.g. optimal, 19 iterations, 177.5 ms."}
    PlanDocument:
      description: What `pitwall plan --format json` prints.
      allOf:
        - {$ref: "#/components/schemas/RaceHeader"}
        - type: object
          required: [fuel_load_kg, pit_laps, optimal, heuristic, gain_s]
          properties:
            fuel_load_kg: {$ref: "#/components/schemas/RaceHeader/properties/fuel_load_kg"}
            pit_laps: {type: array, items: {type: integer}}
            optimal: {$ref: "#/components/schemas/RacePlanDoc"}
            heuristic: {$ref: "#/components/schemas/RacePlanDoc"}
            heuristic_rule:
              enum: [equal-split, hold-mid-window]
              description: >-
                The heuristic's battery rule, from the rules (docs/strategy.md): equal-split is
                eq. (69), the 2014-21 comparison; hold-mid-window brings the store to the
                middle of its window, holds it and empties it on the last lap (rules without a
                per-lap deploy limit, 2026).
            gain_s: {type: [number, "null"], description: Heuristic minus optimal race time.}
            comparison:
              type: object
              description: Per lap, Δ := heuristic - optimal (Fig. 12).
              properties:
                total_s: {type: number}
                laps:
                  type: array
                  items:
                    type: object
                    required: [lap, fuel_diff_mj, battery_diff_mj, lap_time_diff_s]
                    properties:
                      lap: {type: integer}
                      fuel_diff_mj: {type: number}
                      battery_diff_mj: {type: number}
                      battery_start_diff_mj: {type: number}
                      mass_diff_kg: {type: number}
                      lap_time_diff_s: {type: number}
                      race_time_diff_s: {type: number}
                totals:
                  type: object
                  description: The plans' totals, heuristic - optimal.
                  properties:
                    race_time_diff_s: {type: [number, "null"]}
                    fuel_diff_mj: {type: [number, "null"]}
                    fuel_left_diff_kg: {type: [number, "null"]}
                    battery_end_diff_mj: {type: [number, "null"]}
                    mass_end_diff_kg: {type: [number, "null"]}
            post_evaluation:
              type: object
              description: With post_evaluate, the lap solver's race times of both plans.
    PlanObject:
      example:
        {
         "created_at": "2026-12-13T18:02:24.965Z",
         "id": "fc268f0b96563675568f74a988ac74be245839794f226dde3ed9dc5014f95fd8",
         "inputs_hash": "fc268f0b96563675568f74a988ac74be245839794f226dde3ed9dc5014f95fd8",
         "kind": "plan",
         "request": {
          "laps": 57,
          "track": "bahrain"
         },
         "result": {
          "battery_init_mj": 4.0,
          "battery_window_mj": 4.0,
          "car": "f1-2021",
          "car_mass_kg": 752.0,
          "comparison": {
           "laps": [
            {
             "battery_diff_mj": 0.471753,
             "battery_start_diff_mj": 0.0,
             "fuel_diff_mj": -2.15073,
             "lap": 1,
             "lap_time_diff_s": 0.468043,
             "mass_diff_kg": 0.0,
             "race_time_diff_s": 0.468043
            },
            {
             "battery_diff_mj": 0.0699413,
             "battery_start_diff_mj": 0.471753,
             "fuel_diff_mj": -2.24635,
             "lap": 2,
             "lap_time_diff_s": 0.434144,
             "mass_diff_kg": 0.0495103,
             "race_time_diff_s": 0.902187
            }
           ],
           "total_s": 2.2441
          },
          "failure": "",
          "final_battery_min_mj": 0.0,
          "final_fuel_min_kg": 0.0,
          "fuel_load_kg": 110.0,
          "fuel_load_max_kg": 110.0,
          "fuel_load_source": "race fuel allowance",
          "gain_s": 2.2441,
          "h_lhv_mj_per_kg": 43.44,
          "heuristic": {
           "battery_end_mj": -4.36557e-16,
           "fuel_left_kg": -1.27898e-13,
           "fuel_mj": 4778.4,
           "fuel_used_end_mj": 4778.4,
           "laps": [
            {
             "battery_correction_s": 0.210409,
             "battery_mj": -0.0701754,
             "battery_start_mj": 4.0,
             "forced": false,
             "fuel_kg": 1.92982,
             "fuel_mj": 83.8316,
             "fuel_used_start_mj": 0.0,
             "in_range": true,
             "kind": "normal",
             "lap": 1,
             "lap_time_s": 96.4141,
             "mass_kg": 862.0,
             "nominal_s": 96.2037
            },
            {
             "battery_correction_s": 0.183704,
             "battery_mj": -0.0701754,
             "battery_start_mj": 3.92982,
             "forced": false,
             "fuel_kg": 1.92982,
             "fuel_mj": 83.8316,
             "fuel_used_start_mj": 83.8316,
             "in_range": true,
             "kind": "normal",
             "lap": 2,
             "lap_time_s": 96.3353,
             "mass_kg": 860.07,
             "nominal_s": 96.1516
            }
           ],
           "mass_end_kg": 752.0,
           "race_time_s": 5370.23,
           "warnings": []
          },
          "laps": 57,
          "maps": {
           "normal": {
            "found_by": "inputs",
            "map_id": "9e262a6ad3ea020f206c63eb8fa7672a3687ee23662f0070567875690c9aad37",
            "variant": "nominal"
           }
          },
          "ok": true,
          "optimal": {
           "battery_end_mj": 2.08665e-09,
           "binding_constraint": "",
           "binding_lap": 0,
           "diagnostics": {
            "complementarity": 3.03912e-09,
            "constraint_violation": 5.40012e-13,
            "constraints": 399,
            "dual_infeasibility": 6.65764e-09,
            "epigraph_gap_s": 2.01163e-09,
            "ipopt_time_s": 0.118597,
            "iterations": 20,
            "objective_s": 5367.98,
            "variables": 402,
            "wall_time_s": 0.11996,
            "warm_started": false
           },
           "fuel_left_kg": 1.83732e-10,
           "fuel_mj": 4778.4,
           "fuel_used_end_mj": 4778.4,
           "laps": [
            {
             "battery_correction_s": 0.214025,
             "battery_mj": -0.541928,
             "battery_start_mj": 4.0,
             "forced": false,
             "fuel_kg": 1.97933,
             "fuel_mj": 85.9823,
             "fuel_used_start_mj": 0.0,
             "in_range": true,
             "kind": "normal",
             "lap": 1,
             "lap_time_s": 95.9461,
             "mass_kg": 862.0,
             "nominal_s": 95.732
            },
            {
             "battery_correction_s": 0.0,
             "battery_mj": -0.140117,
             "battery_start_mj": 3.45807,
             "forced": false,
             "fuel_kg": 1.98154,
             "fuel_mj": 86.0779,
             "fuel_used_start_mj": 85.9823,
             "in_range": true,
             "kind": "normal",
             "lap": 2,
             "lap_time_s": 95.9011,
             "mass_kg": 860.021,
             "nominal_s": 95.9011
            }
           ],
           "mass_end_kg": 752.0,
           "minimum_fuel_load_kg": 88.0,
           "ok": true,
           "race_time_s": 5367.98,
           "reason": "",
           "status": "optimal",
           "warnings": []
          },
          "pit_laps": [],
          "regulations": "f1-2014-2021",
          "track": "bahrain"
         },
         "status": "ready",
         "updated_at": "2026-12-13T18:02:24.965Z"
        }
      allOf:
        - {$ref: "#/components/schemas/StoredObject"}
        - properties:
            kind: {const: plan}
            request: {$ref: "#/components/schemas/PlanRequest"}
            result:
              oneOf:
                - {$ref: "#/components/schemas/PlanDocument"}
                - type: object
                  description: Being post-evaluated.
                  required: [job_id]
                  properties:
                    job_id: {$ref: "#/components/schemas/Hash"}
    SweepDocument:
      description: What `pitwall sweep --format json` prints (Fig. 13).
      allOf:
        - {$ref: "#/components/schemas/RaceHeader"}
        - type: object
          required: [sweep, points, optimal_fuel_load_kg, optimal_race_time_s, optimum_at_edge]
          properties:
            sweep:
              type: object
              properties:
                from_kg: {type: number}
                to_kg: {type: number}
                points: {type: integer}
                refine: {type: boolean}
                refine_tolerance_kg: {type: number}
            points:
              type: array
              items: {$ref: "#/components/schemas/SweepPoint"}
            refinement:
              type: array
              items: {$ref: "#/components/schemas/SweepPoint"}
            solves: {type: integer, description: Points and refinement solves.}
            minimum_fuel_load_kg: {type: [number, "null"], description: The least fuel load that finishes.}
            maximum_fuel_load_kg: {type: [number, "null"]}
            optimal_fuel_load_kg: {type: [number, "null"]}
            optimal_race_time_s: {type: [number, "null"]}
            optimum_at_edge: {type: boolean}
            optimum_edge: {enum: [upper, lower, null], description: "The end of the range the best grid point is at, or null inside it."}
            advice:
              type: [string, "null"]
              description: >-
                What to make of an optimum at an end of the range: at the rules' or the tank's
                limit, that the maximum allowed fuel load is optimal; at the least fuel load
                that finishes, that it is optimal; at an end the request chose, to widen the
                range. Null inside the range.
            sensitivity:
              oneOf:
                - {type: "null"}
                - type: object
                  properties:
                    minus_5pct_fuel_kg: {type: number}
                    minus_5pct_cost_s: {type: [number, "null"]}
                    minus_5pct_cost_pct: {type: [number, "null"]}
                    plus_5pct_fuel_kg: {type: number}
                    plus_5pct_cost_s: {type: [number, "null"]}
                    plus_5pct_cost_pct: {type: [number, "null"]}
            warnings: {type: array, items: {type: string}}
            wall_time_s: {type: number}
    SweepPoint:
      type: object
      required: [fuel_load_kg, status, race_time_s]
      properties:
        fuel_load_kg: {type: number}
        status: {type: string}
        race_time_s: {type: [number, "null"]}
        vs_optimum_s: {type: [number, "null"], description: Race time over the optimum's.}
        vs_optimum_pct: {type: [number, "null"]}
        iterations: {type: integer}
        wall_time_s: {type: number}
    SweepObject:
      example:
        {
         "created_at": "2026-12-13T18:02:25.357Z",
         "id": "d5884d85fa1039a543fcb55a72c15dcca3c3dea1933807e6ee54b51449c3c8ae",
         "inputs_hash": "d5884d85fa1039a543fcb55a72c15dcca3c3dea1933807e6ee54b51449c3c8ae",
         "kind": "sweep",
         "request": {
          "from_kg": 100,
          "laps": 57,
          "points": 3,
          "refine": false,
          "to_kg": 110,
          "track": "bahrain"
         },
         "result": {
          "battery_init_mj": 4.0,
          "battery_window_mj": 4.0,
          "car": "f1-2021",
          "car_mass_kg": 752.0,
          "failure": "",
          "final_battery_min_mj": 0.0,
          "final_fuel_min_kg": 0.0,
          "fuel_load_max_kg": 110.0,
          "h_lhv_mj_per_kg": 43.44,
          "laps": 57,
          "maps": {
           "normal": {
            "found_by": "inputs",
            "map_id": "9e262a6ad3ea020f206c63eb8fa7672a3687ee23662f0070567875690c9aad37",
            "variant": "nominal"
           }
          },
          "maximum_fuel_load_kg": 110.0,
          "minimum_fuel_load_kg": 88.0,
          "ok": true,
          "optimal_fuel_load_kg": 110.0,
          "optimal_race_time_s": 5367.98,
          "optimum_at_edge": true,
          "optimum_edge": "upper",
          "advice": "the maximum allowed fuel load (110.00 kg) is optimal: the race is fastest with all the fuel the rules and the tank allow",
          "points": [
           {
            "fuel_load_kg": 100.0,
            "iterations": 19,
            "race_time_s": 5434.42,
            "status": "optimal",
            "wall_time_s": 0.183481
           },
           {
            "fuel_load_kg": 105.0,
            "iterations": 10,
            "race_time_s": 5391.3,
            "status": "optimal",
            "wall_time_s": 0.0712961
           }
          ],
          "refinement": [],
          "regulations": "f1-2014-2021",
          "sensitivity": {
           "minus_5pct_cost_pct": 0.514711,
           "minus_5pct_cost_s": 27.6296,
           "minus_5pct_fuel_kg": 104.5,
           "plus_5pct_cost_pct": null,
           "plus_5pct_cost_s": null,
           "plus_5pct_fuel_kg": 115.5
          },
          "sweep": {
           "from_kg": 100.0,
           "points": 3,
           "refine": false,
           "refine_tolerance_kg": 0.1,
           "to_kg": 110.0
          },
          "track": "bahrain",
          "wall_time_s": 0.361359,
          "warnings": []
         },
         "status": "ready",
         "updated_at": "2026-12-13T18:02:25.357Z"
        }
      allOf:
        - {$ref: "#/components/schemas/StoredObject"}
        - properties:
            kind: {const: sweep}
            request: {$ref: "#/components/schemas/SweepRequest"}
            result: {$ref: "#/components/schemas/SweepDocument"}

    MpcSessionRequest:
      allOf:
        - {$ref: "#/components/schemas/RaceBase"}
      properties:
        pit_laps: {$ref: "#/components/schemas/PitLaps"}
      unevaluatedProperties: false
    MpcLapRequest:
      type: object
      required: [lap, fuel_mj, battery_mj]
      properties:
        lap: {type: integer, minimum: 1, maximum: 200, description: The lap just completed (k).}
        fuel_mj: {type: number, minimum: 0, maximum: 100000, description: "E_f: fuel energy used since the start."}
        battery_mj: {type: number, minimum: -1000, maximum: 1000, description: "E_b: the battery's energy now."}
        events: {$ref: "#/components/schemas/RaceEvents"}
      additionalProperties: false
    MpcStepDocument:
      example:
        {
         "battery_init_mj": 4.0,
         "battery_window_mj": 4.0,
         "car": "f1-2021",
         "car_mass_kg": 752.0,
         "events": {
          "forced": [],
          "pit_stops": [],
          "safety_cars": []
         },
         "failure": "",
         "final_battery_min_mj": 0.0,
         "final_fuel_min_kg": 0.0,
         "fuel_load_kg": 110.0,
         "fuel_load_max_kg": 110.0,
         "fuel_load_source": "race fuel allowance",
         "h_lhv_mj_per_kg": 43.44,
         "lap": 1,
         "laps": 57,
         "maps": {
          "normal": {
           "found_by": "inputs",
           "map_id": "9e262a6ad3ea020f206c63eb8fa7672a3687ee23662f0070567875690c9aad37",
           "variant": "nominal"
          }
         },
         "measured": {
          "battery_mj": 3.9,
          "fuel_used_mj": 83.0
         },
         "ok": true,
         "plan": {
          "battery_end_mj": 2.02318e-09,
          "binding_constraint": "",
          "binding_lap": 0,
          "diagnostics": {
           "complementarity": 1.23168e-09,
           "constraint_violation": 6.53699e-13,
           "constraints": 399,
           "dual_infeasibility": 9.79581e-10,
           "epigraph_gap_s": 1.99437e-09,
           "ipopt_time_s": 0.177518,
           "iterations": 19,
           "objective_s": 5374.72,
           "variables": 402,
           "wall_time_s": 0.178066,
           "warm_started": false
          },
          "fuel_left_kg": 1.42634e-10,
          "fuel_mj": 4695.4,
          "fuel_used_end_mj": 4778.4,
          "laps": [
           {
            "battery_correction_s": 0.171564,
            "battery_mj": -0.442619,
            "battery_start_mj": 3.9,
            "forced": false,
            "fuel_kg": 1.94748,
            "fuel_mj": 84.5987,
            "fuel_used_start_mj": 83.0,
            "in_range": true,
            "kind": "normal",
            "lap": 1,
            "lap_time_s": 96.0227,
            "mass_kg": 860.089,
            "nominal_s": 95.8512
           },
           {
            "battery_correction_s": 0.0,
            "battery_mj": -0.134011,
            "battery_start_mj": 3.45738,
            "forced": false,
            "fuel_kg": 1.94876,
            "fuel_mj": 84.654,
            "fuel_used_start_mj": 167.599,
            "in_range": true,
            "kind": "normal",
            "lap": 2,
            "lap_time_s": 95.969,
            "mass_kg": 858.142,
            "nominal_s": 95.969
           }
          ],
          "mass_end_kg": 752.0,
          "minimum_fuel_load_kg": 89.9107,
          "ok": true,
          "race_time_s": 5374.72,
          "reason": "",
          "status": "optimal",
          "warnings": []
         },
         "regulations": "f1-2014-2021",
         "status": "optimal",
         "targets": {
          "battery_mj": -0.442619,
          "fuel_kg": 1.94748,
          "fuel_mj": 84.5987,
          "lap": 1
         },
         "track": "bahrain"
        }
      description: What `pitwall mpc step --format json` prints.
      allOf:
        - {$ref: "#/components/schemas/RaceHeader"}
        - type: object
          required: [fuel_load_kg, lap, measured, events, status, targets, plan]
          properties:
            lap: {type: integer, minimum: 1}
            measured:
              type: object
              properties:
                fuel_used_mj: {type: number}
                battery_mj: {type: number}
            events: {$ref: "#/components/schemas/RaceEventsDocument"}
            status: {type: string}
            targets:
              type: object
              description: This lap's allocation.
              required: [lap, fuel_mj, battery_mj, fuel_kg]
              properties:
                lap: {type: integer}
                fuel_mj: {type: number}
                battery_mj: {type: number}
                fuel_kg: {type: number}
            plan: {$ref: "#/components/schemas/RacePlanDoc"}
    MpcLap:
      type: object
      required: [lap, measurement, result]
      properties:
        lap: {type: integer, minimum: 1}
        measurement: {$ref: "#/components/schemas/MpcLapRequest"}
        result: {$ref: "#/components/schemas/MpcStepDocument"}
    MpcLapList:
      type: object
      required: [items]
      properties:
        items:
          type: array
          items: {$ref: "#/components/schemas/MpcLap"}
    MpcSessionObject:
      example:
        {
         "created_at": "2026-12-13T18:02:25.502Z",
         "id": "ae17fc6e0a646e8eabf2e7630aebd413",
         "inputs_hash": "f4d2dce92e5a262239f6b898aaeea098e3eb55227252dda15afb1761cca9b024",
         "kind": "mpc_session",
         "request": {
          "laps": 57,
          "track": "bahrain"
         },
         "result": {
          "laps": 0,
          "plan": {
           "battery_init_mj": 4.0,
           "battery_window_mj": 4.0,
           "car": "f1-2021",
           "car_mass_kg": 752.0,
           "comparison": {
            "laps": [
             {
              "battery_diff_mj": 0.471753,
              "battery_start_diff_mj": 0.0,
              "fuel_diff_mj": -2.15073,
              "lap": 1,
              "lap_time_diff_s": 0.468043,
              "mass_diff_kg": 0.0,
              "race_time_diff_s": 0.468043
             },
             {
              "battery_diff_mj": 0.0699413,
              "battery_start_diff_mj": 0.471753,
              "fuel_diff_mj": -2.24635,
              "lap": 2,
              "lap_time_diff_s": 0.434144,
              "mass_diff_kg": 0.0495103,
              "race_time_diff_s": 0.902187
             }
            ],
            "total_s": 2.2441
           },
           "failure": "",
           "final_battery_min_mj": 0.0,
           "final_fuel_min_kg": 0.0,
           "fuel_load_kg": 110.0,
           "fuel_load_max_kg": 110.0,
           "fuel_load_source": "race fuel allowance",
           "gain_s": 2.2441,
           "h_lhv_mj_per_kg": 43.44,
           "heuristic": {
            "battery_end_mj": -4.36557e-16,
            "fuel_left_kg": -1.27898e-13,
            "fuel_mj": 4778.4,
            "fuel_used_end_mj": 4778.4,
            "laps": [
             {
              "battery_correction_s": 0.210409,
              "battery_mj": -0.0701754,
              "battery_start_mj": 4.0,
              "forced": false,
              "fuel_kg": 1.92982,
              "fuel_mj": 83.8316,
              "fuel_used_start_mj": 0.0,
              "in_range": true,
              "kind": "normal",
              "lap": 1,
              "lap_time_s": 96.4141,
              "mass_kg": 862.0,
              "nominal_s": 96.2037
             },
             {
              "battery_correction_s": 0.183704,
              "battery_mj": -0.0701754,
              "battery_start_mj": 3.92982,
              "forced": false,
              "fuel_kg": 1.92982,
              "fuel_mj": 83.8316,
              "fuel_used_start_mj": 83.8316,
              "in_range": true,
              "kind": "normal",
              "lap": 2,
              "lap_time_s": 96.3353,
              "mass_kg": 860.07,
              "nominal_s": 96.1516
             }
            ],
            "mass_end_kg": 752.0,
            "race_time_s": 5370.23,
            "warnings": []
           },
           "laps": 57,
           "maps": {
            "normal": {
             "found_by": "inputs",
             "map_id": "9e262a6ad3ea020f206c63eb8fa7672a3687ee23662f0070567875690c9aad37",
             "variant": "nominal"
            }
           },
           "ok": true,
           "optimal": {
            "battery_end_mj": 2.08665e-09,
            "binding_constraint": "",
            "binding_lap": 0,
            "diagnostics": {
             "complementarity": 3.03912e-09,
             "constraint_violation": 5.40012e-13,
             "constraints": 399,
             "dual_infeasibility": 6.65764e-09,
             "epigraph_gap_s": 2.01163e-09,
             "ipopt_time_s": 0.121664,
             "iterations": 20,
             "objective_s": 5367.98,
             "variables": 402,
             "wall_time_s": 0.122173,
             "warm_started": false
            },
            "fuel_left_kg": 1.83732e-10,
            "fuel_mj": 4778.4,
            "fuel_used_end_mj": 4778.4,
            "laps": [
             {
              "battery_correction_s": 0.214025,
              "battery_mj": -0.541928,
              "battery_start_mj": 4.0,
              "forced": false,
              "fuel_kg": 1.97933,
              "fuel_mj": 85.9823,
              "fuel_used_start_mj": 0.0,
              "in_range": true,
              "kind": "normal",
              "lap": 1,
              "lap_time_s": 95.9461,
              "mass_kg": 862.0,
              "nominal_s": 95.732
             },
             {
              "battery_correction_s": 0.0,
              "battery_mj": -0.140117,
              "battery_start_mj": 3.45807,
              "forced": false,
              "fuel_kg": 1.98154,
              "fuel_mj": 86.0779,
              "fuel_used_start_mj": 85.9823,
              "in_range": true,
              "kind": "normal",
              "lap": 2,
              "lap_time_s": 95.9011,
              "mass_kg": 860.021,
              "nominal_s": 95.9011
             }
            ],
            "mass_end_kg": 752.0,
            "minimum_fuel_load_kg": 88.0,
            "ok": true,
            "race_time_s": 5367.98,
            "reason": "",
            "status": "optimal",
            "warnings": []
           },
           "pit_laps": [],
           "regulations": "f1-2014-2021",
           "track": "bahrain"
          }
         },
         "status": "ready",
         "updated_at": "2026-12-13T18:02:25.502Z"
        }
      allOf:
        - {$ref: "#/components/schemas/StoredObject"}
        - properties:
            id: {type: string, pattern: "^[0-9a-f]{32}$", description: "Random: sessions are stateful, never shared."}
            kind: {const: mpc_session}
            request: {$ref: "#/components/schemas/MpcSessionRequest"}
            result:
              type: object
              required: [plan, laps]
              properties:
                plan:
                  description: The initial plan (a plan document), then the latest MPC step's plan.
                  oneOf:
                    - {$ref: "#/components/schemas/PlanDocument"}
                    - {$ref: "#/components/schemas/RacePlanDoc"}
                laps: {type: integer, minimum: 0, description: Laps posted so far.}
            laps:
              type: array
              description: "GET only: the laps posted so far."
              items: {$ref: "#/components/schemas/MpcLap"}

    BatchItemRequest:
      type: object
      required: [kind, request]
      properties:
        kind: {enum: [plan, sweep]}
        request: {type: object, description: A plan or sweep request body.}
      additionalProperties: false
    BatchRequest:
      type: object
      required: [items]
      properties:
        items:
          type: array
          minItems: 1
          maxItems: 100
          items: {$ref: "#/components/schemas/BatchItemRequest"}
      additionalProperties: false
    BatchItem:
      type: object
      required: [n, kind, state, result_url, error]
      properties:
        n: {type: integer, minimum: 0}
        kind: {enum: [plan, sweep]}
        state:
          enum: [queued, succeeded, failed]
          description: >-
            An item is solved in one go (server/job_runner.cpp): queued until then, and stays
            queued when its batch is cancelled first.
        result_url: {type: [string, "null"]}
        error:
          oneOf:
            - {type: "null"}
            - {$ref: "#/components/schemas/Problem"}
        object:
          description: "GET /v1/batches/{id}/items/{n} only, when done: the plan or sweep."
          oneOf:
            - {$ref: "#/components/schemas/PlanObject"}
            - {$ref: "#/components/schemas/SweepObject"}
    BatchAccepted:
      type: object
      required: [batch_id, url, job]
      properties:
        batch_id: {$ref: "#/components/schemas/Hash"}
        url: {type: string}
        job:
          oneOf:
            - {$ref: "#/components/schemas/Job"}
            - {type: "null"}
    BatchObject:
      allOf:
        - {$ref: "#/components/schemas/StoredObject"}
        - properties:
            kind: {const: batch}
            request: {$ref: "#/components/schemas/BatchRequest"}
            result:
              type: object
              required: [job_id, items]
              properties:
                job_id: {$ref: "#/components/schemas/Hash"}
                items: {type: integer, minimum: 1, maximum: 100}
            job:
              oneOf:
                - {$ref: "#/components/schemas/Job"}
                - {type: "null"}
            items:
              type: array
              items: {$ref: "#/components/schemas/BatchItem"}
