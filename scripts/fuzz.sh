#!/usr/bin/env bash
# Fuzzing (docs/fuzzing.md): builds every libFuzzer target of tests/fuzz with
# clang, ASan and UBSan in a separate build folder, then runs each for SECONDS
# from its seed corpus (tests/fuzz/corpus/<target>/; what a run discovers goes
# to the build folder, never into the repository). Exit 1 on any crash, leak,
# sanitizer report, hang or memory blow-up; the input that caused it is kept
# as BUILD/fuzz-artifacts/<target>-crash-* (add it to the target's corpus
# folder with the fix: the normal build's fuzz_corpus_<target> test replays it).
#   scripts/fuzz.sh SECONDS [TARGET...]      # default: every target
#   MAPFW_FUZZ_BUILD_DIR=build-fuzz  MAPFW_FUZZ_STRICT=1 (also refuse errors that are not InputError)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
seconds="${1:?usage: scripts/fuzz.sh SECONDS [TARGET...]}"
shift
build_dir="${MAPFW_FUZZ_BUILD_DIR:-build-fuzz}"
jobs="${MAPFW_JOBS:-$(nproc)}"

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# No trainer: libtorch is not built with the sanitizers.
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DMAPFW_FUZZ=ON -DMAPFW_BUILD_BENCH=OFF -DCMAKE_DISABLE_FIND_PACKAGE_Torch=ON "${launcher[@]}" >/dev/null
cmake --build "$build_dir" -j"$jobs" --target fuzzers

targets=("$@")
if ((${#targets[@]} == 0)); then
  for dir in tests/fuzz/corpus/*/; do targets+=("$(basename "$dir")"); done
fi

# Every finding is fatal; leaks are reported at exit. ASan keeps freed memory in a
# quarantine (256 MB by default) to catch use-after-free; held against the 512 MB
# RSS limit below it turned an input that briefly used 25 MB into an out-of-memory
# "finding" after 200,000 runs. 32 MB still catches a use shortly after a free.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:quarantine_size_mb=32}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
artifacts="$build_dir/fuzz-artifacts"
mkdir -p "$artifacts"
summary="$build_dir/fuzz-summary.txt"
: > "$summary"
failed=()
for t in "${targets[@]}"; do
  bin="$build_dir/tests/fuzz/fuzz_$t"
  [ -x "$bin" ] || { echo "fuzz: no target fuzz_$t" >&2; exit 2; }
  work="$build_dir/fuzz-corpus/$t"
  mkdir -p "$work"
  log="$build_dir/fuzz-$t.log"
  # -rss_limit_mb, -malloc_limit_mb: a parser that allocates far beyond what its input (at most
  # 64 KB here) justifies is a finding, not a pass: 512 MB of resident memory in all (ASan's
  # shadow included), 128 MB in one allocation.
  # -timeout: one input running longer than this is a hang.
  set +e
  "$bin" "$work" "tests/fuzz/corpus/$t" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=512 -malloc_limit_mb=128 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$artifacts/$t-" >"$log" 2>&1
  rc=$?
  set -e
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  printf '%-16s %8s runs  cov %6s  exit %d\n' "$t" "${runs:-?}" "${cov:-?}" "$rc" | tee -a "$summary"
  if ((rc != 0)); then
    failed+=("$t")
    grep -m1 -E 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error|SUMMARY|refused by an exception' "$log" >&2 || true
    echo "fuzz: $t failed, see $log and $artifacts/$t-*" >&2
  fi
done
if ((${#failed[@]})); then
  echo "fuzz: FAILED: ${failed[*]}" >&2
  exit 1
fi
echo "fuzz: ${#targets[@]} target(s), ${seconds} s each, no findings"
