# Pitwall in a container: build stage and runtime stage, both Debian bookworm. The build
# stage runs the project's own scripts/install-deps.sh, so what CI tests on a Debian machine is
# what this image builds. This machine has no Docker engine: the image is not built in CI.
#
#   docker build -f docker/Dockerfile -t pitwall .
#   docker run --rm pitwall lap --track bahrain
FROM debian:bookworm AS build
WORKDIR /src
COPY scripts/install-deps.sh scripts/install-deps.sh
RUN ./scripts/install-deps.sh
COPY . .
RUN cmake --preset release -DPITWALL_BUILD_TESTS=OFF -DPITWALL_BUILD_BENCH=OFF \
 && cmake --build --preset release \
 && install -D build/release/cli/pitwall /out/usr/local/bin/pitwall \
 && mkdir -p /out/usr/local/share/pitwall \
 && cp -r data /out/usr/local/share/pitwall/data

FROM debian:bookworm
# Runtime libraries only: Ipopt with MUMPS (sequential) and single-threaded OpenBLAS, SQLite, OpenSSL.
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends coinor-libipopt1v5 libmumps-seq-5.5 \
      libopenblas0-serial libsqlite3-0 libssl3 \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --create-home --home-dir /var/lib/pitwall pitwall
COPY --from=build /out/ /
ENV PITWALL_DATA_DIR=/usr/local/share/pitwall/data \
    PITWALL_CACHE_DIR=/var/lib/pitwall/cache \
    OPENBLAS_NUM_THREADS=1
USER pitwall
VOLUME /var/lib/pitwall
ENTRYPOINT ["pitwall"]
CMD ["lap", "--track", "bahrain"]
