# Pitwall in a container: build stage and runtime stage, both Debian bookworm. The build
# stage runs the project's own scripts/install-deps.sh, so what CI tests on a Debian machine is
# what this image builds. This machine has no Docker engine: the image is not built in CI.
#
#   docker build -f docker/Dockerfile -t pitwall .
#   docker run --rm -p 8080:8080 -v pitwall-data:/var/lib/pitwall pitwall    # the service
#   docker run --rm pitwall lap --track bahrain                               # the CLI
#   docker compose -f docker/compose.yaml up -d                               # see compose.yaml
FROM debian:bookworm AS build
WORKDIR /src
COPY scripts/install-deps.sh scripts/install-deps.sh
RUN ./scripts/install-deps.sh
COPY . .
# A build/ folder copied from the host (there is no .dockerignore) holds CMake caches of other
# paths: start from a clean one.
RUN rm -rf build \
 && cmake --preset release -DPITWALL_BUILD_TESTS=OFF -DPITWALL_BUILD_BENCH=OFF \
 && cmake --build --preset release \
 && install -D build/release/cli/pitwall /out/usr/local/bin/pitwall \
 && mkdir -p /out/usr/local/share/pitwall \
 && cp -r data /out/usr/local/share/pitwall/data \
 && install -m 0644 openapi.yaml /out/usr/local/share/pitwall/openapi.yaml

FROM debian:bookworm
# Runtime libraries only: Ipopt with MUMPS (sequential) and single-threaded OpenBLAS, SQLite,
# OpenSSL, Debian's compiled cpp-httplib (the server links libcpp-httplib.so.0.11), and curl
# for the HEALTHCHECK.
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends coinor-libipopt1v5 libmumps-seq-5.5 \
      libopenblas0-serial libsqlite3-0 libssl3 libcpp-httplib0.11 curl ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --create-home --home-dir /var/lib/pitwall pitwall
COPY --from=build /out/ /
# PITWALL_DATA_DIR: the built-in cars, rules, tracks, grids and maps; the server finds
# openapi.yaml beside it (/usr/local/share/pitwall/openapi.yaml) for GET /openapi.yaml.
# PITWALL_CACHE_DIR: computed artifacts (map builds and fitted maps), on the volume.
ENV PITWALL_DATA_DIR=/usr/local/share/pitwall/data \
    PITWALL_CACHE_DIR=/var/lib/pitwall/cache \
    OPENBLAS_NUM_THREADS=1
USER pitwall
WORKDIR /var/lib/pitwall
VOLUME /var/lib/pitwall
EXPOSE 8080
# Liveness only (/healthz): /readyz answers 503 while the queue is full, which is load, not a
# reason for the orchestrator to restart the container.
HEALTHCHECK --interval=30s --timeout=5s --start-period=20s --retries=3 \
  CMD curl -fsS --max-time 4 http://127.0.0.1:8080/healthz || exit 1
# SIGTERM: graceful shutdown (stop accepting, finish or checkpoint jobs, close the database).
STOPSIGNAL SIGTERM
ENTRYPOINT ["pitwall"]
CMD ["serve", "--host", "0.0.0.0", "--port", "8080", "--db", "/var/lib/pitwall/pitwall.db"]
