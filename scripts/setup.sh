#!/usr/bin/env bash
# mapfw set-up: installs missing Debian packages, builds, then either runs the
# main job (`run`) or the test suite (`test`). Safe to re-run: apt-get is only
# called when a package is missing.
#   scripts/setup.sh run    # build + small embedded evaluation, prints a success-rate table
#   scripts/setup.sh test   # build + every CTest suite, the deployment check (containers), then the unit suite under
#                           # ASan + UBSan and every fuzz target for a bounded time
#                           # (MAPFW_SANITIZE_CHECKS=0 skips that second part)
set -euo pipefail
mode="${1:-run}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"

# One list of what the project needs from Debian (layer in the comment).
packages=(
  cmake g++ ninja-build pkg-config git                      # build
  libgtest-dev libgmock-dev libbenchmark-dev                # tests, benchmarks
  libcli11-dev nlohmann-json3-dev libyaml-cpp-dev libspdlog-dev  # app
  libeigen3-dev                                             # model
  python3-yaml                                              # instance test: POGEMA's procedure in Python reads maps.yaml
  python3-numpy                                             # numpy Generator + tokens .npy tests (numpy run at test time)
  python3-torch                                             # interop tests: PyTorch reference networks and torch.load of our exports
  pybind11-dev                                              # python: the mapfw Python module (python/, docs/python.md)
  python3-pytest                                            # python: the module's tests (tests/python) run by CTest
  nodejs                                                    # arrow e2e test: apache-arrow (npm) reads our Arrow files
  libtorch-dev libopenblas0-pthread                         # train (libtorch CPU)
  libosmium2-dev libprotozero-dev libbz2-dev libexpat1-dev zlib1g-dev libpng-dev libssl-dev  # osm
  libsqlite3-dev sqlite3 libgrpc++-dev libprotobuf-dev protobuf-compiler protobuf-compiler-grpc openssl
  prometheus-cpp-dev libabsl-dev                            # service (absl: the coordinator tunes gRPC's mutexes)
  chromium                                                  # report (headless render test)
  clang libclang-rt-dev                                     # sanitizer build and libFuzzer (scripts/fuzz.sh)
  ccache                                                    # object files shared between builds and checkouts
  podman runc docker-compose golang-github-containernetworking-plugin-dnsname  # deploy check: containers, compose, service names
  debootstrap prometheus curl                               # deploy check: the debian:12 base, a real Prometheus, promtool
)
# kubectl for the deploy check's `kubectl kustomize`: Debian's kubernetes-client, unless the
# machine has a kubectl already (another package's kubectl conflicts with it).
command -v kubectl >/dev/null 2>&1 || packages+=(kubernetes-client)
# Debian's nodejs comes without npm (a package of its own); NodeSource's nodejs, which some
# images carry, ships npm inside it and conflicts with Debian's npm package.
command -v npm >/dev/null 2>&1 || packages+=(npm)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -q
  "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

build_dir="${MAPFW_BUILD_DIR:-build}"
# ccache where the machine has it (re-runs rebuild little); the same flag as scripts/fuzz.sh,
# so the sanitizer folder is not reconfigured (and rebuilt) when fuzz.sh runs in it.
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# Paths below the checkout's parent are hashed relative, so another clone (CI's, a worktree)
# reuses the same cache entries.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$(dirname "$here")}" CCACHE_NOHASHDIR=1
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}"
cmake --build "$build_dir" -j"$(nproc)"

case "$mode" in
  run)
    # The main job: a small evaluation on generated maps through the embedded service (a
    # coordinator on loopback and 2 worker processes; results kept in build/main-job.sqlite),
    # success-rate table at the end. The trained checkpoint (models/tiny-long-wait) runs in Fast mode
    # with argmax and with seeded sampling (the decoding of MAPF-GPT's published numbers), and in
    # Slow(2) mode sampled, beside greedy, PIBT and LaCAM*; the model is uploaded to the
    # coordinator and named in every row by its SHA-256.
    rm -f "$build_dir/main-job.sqlite" "$build_dir/main-job.sqlite-wal" "$build_dir/main-job.sqlite-shm"
    "$build_dir/app/mapfw" eval --family random --count 16 --seed 0 --agents 8,16,32 --max-steps 128 \
      --solver greedy,pibt,lacam,mapfw-fast,mapfw-fast+sample,mapfw-slow2+sample --model models/tiny-long-wait/model.mfw \
      --time-limit-ms 200 --workers 2 --db "$build_dir/main-job.sqlite"
    ;;
  test)
    # A real Arrow reader for the Arrow export test (tests/arrow/node_reader_test.cpp), from
    # the npm registry into an ignored folder of the checkout; pinned, installed once.
    arrow_js="$here/.cache/node"
    if [ ! -f "$arrow_js/node_modules/apache-arrow/package.json" ]; then
      npm install --prefix "$arrow_js" --no-audit --no-fund apache-arrow@21.2.0 ||
        echo "setup: npm install apache-arrow failed: the Arrow reader test will be skipped" >&2
    fi
    # The long stages (the soak under faults, every fuzz target for a while) run in CI
    # (CI=true) or with MAPFW_LONG_CHECKS=1; a local run does everything else.
    long=0
    [ "${CI:-}" = true ] || [ "${MAPFW_LONG_CHECKS:-0}" = 1 ] && long=1
    exclude='deploy'
    ((long)) || exclude='deploy|long'
    ctest --test-dir "$build_dir" --output-on-failure -j"$(nproc)" --timeout 900 -LE "$exclude"
    # The deployment check alone (it runs a container stack that wants both cores):
    # scripts/deploy-check.sh through CTest, docs/deploy.md. MAPFW_DEPLOY_CHECK=0 skips it.
    if [ "${MAPFW_DEPLOY_CHECK:-1}" != 0 ]; then
      ctest --test-dir "$build_dir" --output-on-failure -L deploy --timeout 2400
    fi
    # Part of every test run, so CI (which runs exactly this command) always has it;
    # MAPFW_SANITIZE_CHECKS=0 skips it for a quick local run.
    if [ "${MAPFW_SANITIZE_CHECKS:-1}" != 0 ]; then
      # The same code under ASan + UBSan (clang, its own build folder, no trainer:
      # libtorch is not instrumented): the unit tests of the folders that read outside
      # input (parsers, readers, the service; MAPFW_SANITIZE_TEST_LAYERS), then, in CI,
      # every fuzz target for MAPFW_FUZZ_SECONDS each (docs/fuzzing.md).
      fuzz_dir="${MAPFW_FUZZ_BUILD_DIR:-build-fuzz}"
      cmake -S . -B "$fuzz_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
        -DMAPFW_FUZZ=ON -DMAPFW_BUILD_BENCH=OFF -DCMAKE_DISABLE_FIND_PACKAGE_Torch=ON "${launcher[@]}" \
        -DMAPFW_TEST_LAYERS="${MAPFW_SANITIZE_TEST_LAYERS:-core;tokens;interop;arrow;osm;eval;service;app;fuzz}"
      cmake --build "$fuzz_dir" -j"$(nproc)"
      ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
        ctest --test-dir "$fuzz_dir" -L unit --output-on-failure -j"$(nproc)" --timeout 900
      if ((long)); then
        MAPFW_FUZZ_BUILD_DIR="$fuzz_dir" scripts/fuzz.sh "${MAPFW_FUZZ_SECONDS:-30}"
      else
        echo "setup: the fuzz stage and the soak test run in CI (CI=true) or with MAPFW_LONG_CHECKS=1"
      fi
    fi
    ;;
  *)
    echo "usage: scripts/setup.sh run|test" >&2
    exit 2
    ;;
esac
