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
# install-deps.sh also runs install-dashboard.sh, which installs the npm packages its lock file
# pins (tests/dashboard/package-lock.json) and vendors the plotting library into
# server/dashboard/vendor/: both are copied first, so this layer is rebuilt only when they change.
COPY scripts/ scripts/
COPY tests/dashboard/package.json tests/dashboard/package-lock.json tests/dashboard/
RUN ./scripts/install-deps.sh
# The root .dockerignore keeps the host's build/, node_modules/ and databases out.
COPY . .
# A build/ folder from the host would hold CMake caches of other paths: start from a clean one.
# `cmake --install` lays out the tree the binary finds on its own (api/data_dir.hpp): bin/pitwall,
# share/pitwall/data, share/pitwall/openapi.yaml and share/pitwall/server/dashboard (with the
# vendored plotting library, checked first: without it the dashboard cannot draw).
RUN rm -rf build \
 && test -f server/dashboard/vendor/uPlot.esm.js \
 && cmake --preset release -DPITWALL_BUILD_TESTS=OFF -DPITWALL_BUILD_BENCH=OFF \
      -DCMAKE_INSTALL_PREFIX=/usr/local \
 && cmake --build --preset release \
 && DESTDIR=/out cmake --install build/release --strip

FROM debian:bookworm
# Runtime libraries only: Ipopt with MUMPS (sequential) and single-threaded OpenBLAS, SQLite,
# OpenSSL, Debian's compiled cpp-httplib (the server links libcpp-httplib.so.0.11), libfmt, and
# curl for the HEALTHCHECK.
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends coinor-libipopt1v5 libmumps-seq-5.5 \
      libopenblas0-serial libsqlite3-0 libssl3 libcpp-httplib0.11 libfmt9 curl ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --user-group --create-home --home-dir /var/lib/pitwall pitwall
COPY --from=build /out/ /
# /usr/local/bin/pitwall finds the built-in cars, rules, tracks, grids and maps in
# /usr/local/share/pitwall/data, openapi.yaml (GET /openapi.yaml) and the dashboard's static files
# (GET /) beside it, with no setting (api/data_dir.hpp; PITWALL_DATA_DIR and PITWALL_DASHBOARD_DIR
# override them). PITWALL_CACHE_DIR: computed artifacts (map builds and fitted maps), on the volume.
ENV PITWALL_CACHE_DIR=/var/lib/pitwall/cache \
    OPENBLAS_NUM_THREADS=1
# Numeric, so that Kubernetes' runAsNonRoot can check it (deploy/k8s runs as 10001 too).
USER 10001:10001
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
