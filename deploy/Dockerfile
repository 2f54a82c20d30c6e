# mapfw image for the coordinator and the workers (docker-compose.yml, deploy/k8s), from
# Debian 12 packages only. Three stages:
#   build     compilers and -dev packages; builds the `mapfw` binary from the source tree
#   runtime   (the default target, the last stage) the shared libraries the binary links,
#             sqlite3 for online backups (docs/deploy.md), the binary; no compilers, no source
#   prebuilt  the same runtime with a binary built outside (scripts/deploy-check.sh: the
#             binary its own build made, on Debian 12 with the same packages), so a test need
#             not compile everything a second time inside the image
#   docker build -f deploy/Dockerfile -t mapfw:latest .
#   docker build -f deploy/Dockerfile --target prebuilt -t mapfw:latest DIR   # DIR: mapfw, deploy/entrypoint.sh
# .dockerignore keeps build trees, caches, databases and the token files out of the context.

FROM debian:12 AS build
ARG DEBIAN_FRONTEND=noninteractive
RUN apt-get update -q \
 && apt-get install -y -q --no-install-recommends \
      cmake g++ ninja-build pkg-config ca-certificates \
      libcli11-dev nlohmann-json3-dev libyaml-cpp-dev libspdlog-dev libeigen3-dev \
      libosmium2-dev libprotozero-dev libbz2-dev libexpat1-dev zlib1g-dev libpng-dev \
      libsqlite3-dev libgrpc++-dev libprotobuf-dev protobuf-compiler protobuf-compiler-grpc \
      prometheus-cpp-dev libabsl-dev libssl-dev \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . /src
# No tests, benchmarks or libtorch trainer in the service image.
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DMAPFW_BUILD_TESTS=OFF -DMAPFW_BUILD_BENCH=OFF \
      -DCMAKE_DISABLE_FIND_PACKAGE_Torch=ON \
 && cmake --build /build --target mapfw \
 && install -D -s /build/app/mapfw /out/mapfw

# What both runtime stages share: the libraries `mapfw` links (ldd of the binary, one package
# each), the entrypoint and the unprivileged user. The entrypoint starts as root only to hand
# the compose secrets (which keep the host file's owner and 0600 mode) to that user, then runs
# mapfw as uid 10001; started as 10001 (Kubernetes' runAsUser) it runs mapfw directly.
FROM debian:12 AS runtime-base
ARG DEBIAN_FRONTEND=noninteractive
RUN apt-get update -q \
 && apt-get install -y -q --no-install-recommends \
      libgrpc++1.51 libgrpc29 libprotobuf32 libabsl20220623 libc-ares2 libre2-9 libssl3 \
      libprometheus-cpp-core1.0 libprometheus-cpp-pull1.0 libcivetweb1 libsqlite3-0 libyaml-cpp0.7 \
      libpng16-16 libbz2-1.0 libexpat1 zlib1g sqlite3 ca-certificates \
 && rm -rf /var/lib/apt/lists/*
RUN groupadd --system --gid 10001 mapfw \
 && useradd --system --uid 10001 --gid 10001 --home-dir /data --shell /usr/sbin/nologin mapfw \
 && mkdir -p /data /run/mapfw && chown mapfw:mapfw /data /run/mapfw && chmod 0700 /run/mapfw
COPY deploy/entrypoint.sh /usr/local/bin/mapfw-entrypoint
WORKDIR /data
EXPOSE 50051 9464
ENTRYPOINT ["/usr/local/bin/mapfw-entrypoint"]
CMD ["--help"]

FROM runtime-base AS prebuilt
COPY mapfw /usr/local/bin/mapfw

FROM runtime-base AS runtime
COPY --from=build /out/mapfw /usr/local/bin/mapfw
