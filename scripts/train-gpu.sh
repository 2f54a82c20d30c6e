#!/usr/bin/env bash
# Trains MAPF-World "small" on a GPU machine for a given number of minutes, on expert
# data generated online by LaCAM* with every CPU core, and writes the engine's weight
# file and the training log to OUTDIR. Needs no network and no package registry:
# a C++20 compiler, CMake, Eigen's headers and an installed PyTorch (pip or conda;
# its bundled libtorch is what the trainer links). See docs/training.md.
#
#   scripts/train-gpu.sh OUTDIR MINUTES
#
# Environment overrides (defaults in brackets):
#   MAPFW_TRAIN_DEVICE [auto]   auto picks cuda when the linked libtorch sees a GPU, else cpu
#   MAPFW_TRAIN_MODEL [small]   tiny | small | base
#   MAPFW_TRAIN_ARGS []         extra mapfw-train options, e.g. "--micro-batch 512 --lr 1e-3"
#   MAPFW_BUILD_DIR [build-gpu] where the lean build goes
#   MAPFW_STREAM_THREADS [nproc-1] expert-data threads (one core is left to the trainer)
#   MAPFW_EXPERT_SECONDS [0.5]  LaCAM* budget per streamed instance
#   PYTHON [python3]            the Python whose torch is used (none: the system libtorch)
set -euo pipefail
if [ $# -ne 2 ]; then
  echo "usage: $0 OUTDIR MINUTES" >&2
  exit 2
fi
out_dir="$1"
minutes="$2"
case "$minutes" in
  ''|*[!0-9.]*) echo "train-gpu: MINUTES must be a number, not '$minutes'" >&2; exit 2 ;;
esac
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${MAPFW_BUILD_DIR:-$here/build-gpu}"
device="${MAPFW_TRAIN_DEVICE:-auto}"
model="${MAPFW_TRAIN_MODEL:-small}"
python="${PYTHON:-python3}"
cores="$(nproc)"
stream_threads="${MAPFW_STREAM_THREADS:-$(( cores > 1 ? cores - 1 : 1 ))}"
expert_seconds="${MAPFW_EXPERT_SECONDS:-0.5}"
mkdir -p "$out_dir"
out_dir="$(cd "$out_dir" && pwd)"
env_file="$out_dir/environment.txt"

say() { echo "train-gpu: $*" | tee -a "$env_file"; }
: > "$env_file"
say "started $(date -u +%Y-%m-%dT%H:%M:%SZ) on $(hostname), $cores cores"
command -v cmake >/dev/null || { say "cmake is missing (pip install cmake works offline only from a wheel cache)"; exit 1; }
command -v c++ >/dev/null || command -v g++ >/dev/null || { say "no C++ compiler (c++/g++) found"; exit 1; }
if command -v nvidia-smi >/dev/null; then
  nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | sed 's/^/train-gpu: gpu: /' | tee -a "$env_file"
else
  say "nvidia-smi not found: expecting to train on the CPU"
fi

# The libtorch to link: the one inside the installed PyTorch if there is one, else the system's.
cmake_args=(-DMAPFW_LEAN=ON -DMAPFW_BUILD_TESTS=OFF -DCMAKE_BUILD_TYPE=Release)
torch_args=()
torch_dir=""
if "$python" -c 'import torch' 2>/dev/null; then
  read -r torch_version torch_prefix torch_dir abi cuda_ok < <("$python" -c '
import os, torch
print(torch.__version__, torch.utils.cmake_prefix_path, os.path.dirname(torch.__file__),
      int(torch._C._GLIBCXX_USE_CXX11_ABI), int(torch.cuda.is_available()))')
  say "PyTorch $torch_version at $torch_dir (CUDA available to Python: $cuda_ok, C++11 ABI $abi)"
  # Every layer must use the ABI libtorch was built with (std::string crosses the boundary).
  cmake_args+=(-DCMAKE_CXX_FLAGS="-D_GLIBCXX_USE_CXX11_ABI=$abi")
  torch_args=(-DCMAKE_PREFIX_PATH="$torch_prefix")
else
  say "no PyTorch in $python: using the system libtorch (e.g. Debian libtorch-dev)"
fi
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)

configure_and_build() {
  rm -rf "$build_dir"
  cmake -S "$here" -B "$build_dir" "${generator[@]}" "${cmake_args[@]}" "$@" >>"$out_dir/build.log" 2>&1 &&
    grep -q "building mapfw_train" "$out_dir/build.log" &&
    cmake --build "$build_dir" --target mapfw-train -j"$cores" >>"$out_dir/build.log" 2>&1
}
: > "$out_dir/build.log"
say "building mapfw-train in $build_dir (log: $out_dir/build.log)"
if ! configure_and_build "${torch_args[@]}"; then
  if [ -n "$torch_dir" ]; then
    # PyTorch's CMake config needs the CUDA toolkit (nvcc) when its wheel is a CUDA build;
    # a machine with only the driver can still link the wheel's libraries directly.
    say "configure/build with PyTorch's CMake config failed; linking $torch_dir/lib directly"
    configure_and_build -DMAPFW_TORCH_PYTHON_DIR="$torch_dir" ||
      { say "retrying without bf16 autocast";
        configure_and_build -DMAPFW_TORCH_PYTHON_DIR="$torch_dir" -DMAPFW_TRAIN_AUTOCAST=OFF; } ||
      { say "build failed, see $out_dir/build.log"; tail -30 "$out_dir/build.log"; exit 1; }
  else
    say "retrying without bf16 autocast"
    configure_and_build "${torch_args[@]}" -DMAPFW_TRAIN_AUTOCAST=OFF || { say "build failed, see $out_dir/build.log"; tail -30 "$out_dir/build.log"; exit 1; }
  fi
fi
trainer="$build_dir/train/mapfw-train"
say "built $trainer"

# Train: fresh LaCAM* rows from every core but one, validation on held-out stream maps,
# as many optimizer steps as fit in MINUTES (the cosine schedule is fitted to them).
read -r -a extra <<< "${MAPFW_TRAIN_ARGS:-}"
cmd=("$trainer" --model "$model" --device "$device" --minutes "$minutes" --steps 0
     --stream-ratio 1 --stream-threads "$stream_threads" --stream-expert-seconds "$expert_seconds"
     --micro-batch 256 --accumulation 16 --eval-every 100 --eval-batches 8 --checkpoint-every 100
     --log-every 10 --out "$out_dir" "${extra[@]}")
echo "${cmd[*]}" > "$out_dir/command.txt"
say "running: ${cmd[*]}"
"${cmd[@]}" 2>&1 | tee "$out_dir/stdout.txt"
status=${PIPESTATUS[0]}
[ "$status" -eq 0 ] || { say "training failed ($status)"; exit "$status"; }
size=$(stat -c %s "$out_dir/model.mfw")
say "weights $out_dir/model.mfw ($size bytes), log $out_dir/train.log"
[ "$size" -le $((16 * 1024 * 1024)) ] || { say "weight file is over 16 MiB"; exit 1; }
