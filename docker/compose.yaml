# The Pitwall service with its database on a named volume.
#
#   docker compose -f docker/compose.yaml up -d --build
#   curl -s http://127.0.0.1:8080/readyz
#   PITWALL_TOKEN=secret docker compose -f docker/compose.yaml up -d    # writes need the token
#
# No test runs this file (CI has no Docker engine): keep it in step with docker/Dockerfile.
# The image is docker/Dockerfile (its CMD: pitwall serve --host 0.0.0.0 --port 8080
# --db /var/lib/pitwall/pitwall.db); every setting below is an environment variable that
# `pitwall serve` reads (cli/cmd_serve.cpp), a flag overriding it.
name: pitwall

services:
  pitwall:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: pitwall:latest
    ports:
      # Published on the host's loopback only; put a TLS proxy in front for other hosts.
      - "127.0.0.1:8080:8080"
    volumes:
      # The SQLite database (WAL: pitwall.db, -wal, -shm), stored tracks/cars/rules and the
      # map builds' point databases. The image's /var/lib/pitwall is owned by the pitwall
      # user, so a new named volume starts out writable by it.
      - pitwall-data:/var/lib/pitwall
    environment:
      PITWALL_WORKERS: ${PITWALL_WORKERS:-0}          # solver worker processes; 0: one per CPU of the container's limit
      PITWALL_QUEUE_LIMIT: ${PITWALL_QUEUE_LIMIT:-16}  # waiting computations before 503
      PITWALL_TIME_LIMIT_S: ${PITWALL_TIME_LIMIT_S:-120}
      PITWALL_TOKEN: ${PITWALL_TOKEN:-}                # non-empty: every POST needs the bearer token
    restart: unless-stopped
    # Graceful shutdown finishes or checkpoints running jobs before the database closes; a
    # killed container still loses nothing acknowledged (jobs resume at the next start).
    stop_signal: SIGTERM
    stop_grace_period: 60s
    healthcheck:
      test: ["CMD", "curl", "-fsS", "--max-time", "4", "http://127.0.0.1:8080/healthz"]
      interval: 30s
      timeout: 5s
      retries: 3
      start_period: 20s

volumes:
  pitwall-data:
