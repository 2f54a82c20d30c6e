# mapfw image for the coordinator and the workers (docker-compose.yml, deploy/k8s), from
# Debian 12 packages only. One stage: the build tools stay in the image, which
# keeps the runtime libraries exactly those the build linked against. sqlite3:
# online backups of the coordinator's database (docs/deploy.md).
#   docker build -f deploy/Dockerfile -t mapfw:latest .
FROM debian:12

ARG DEBIAN_FRONTEND=noninteractive
RUN apt-get update -q \
 && apt-get install -y -q --no-install-recommends \
      cmake g++ ninja-build pkg-config ca-certificates \
      libcli11-dev nlohmann-json3-dev libyaml-cpp-dev libspdlog-dev libeigen3-dev \
      libosmium2-dev libprotozero-dev libbz2-dev libexpat1-dev zlib1g-dev libpng-dev \
      libsqlite3-dev sqlite3 libgrpc++-dev libprotobuf-dev protobuf-compiler protobuf-compiler-grpc \
      prometheus-cpp-dev libssl-dev \
 && rm -rf /var/lib/apt/lists/*

WORKDIR /src
COPY . /src
# No tests, benchmarks or libtorch trainer in the service image.
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DMAPFW_BUILD_TESTS=OFF -DMAPFW_BUILD_BENCH=OFF \
 && cmake --build /build --target mapfw \
 && install -s /build/app/mapfw /usr/local/bin/mapfw \
 && rm -rf /build

# Unprivileged user; the coordinator keeps its SQLite file in /data (a volume).
RUN useradd --system --uid 10001 --home-dir /data mapfw && mkdir -p /data && chown mapfw /data
USER mapfw
WORKDIR /data
EXPOSE 50051 9464
ENTRYPOINT ["/usr/local/bin/mapfw"]
CMD ["--help"]
