// Export throughput: the same shards exported to Arrow (mapf-world and mapf-gpt)
// and, as the baseline in the same run, to .npy (tokens' export_npy). The
// formats run in turn for ROUNDS rounds and each format's fastest run counts
// (the first run of all also pays for reading the shards into the page cache).
// Wall time depends on the disk and on other jobs; CPU time (this process,
// user + system) less so: both are printed, each with its ratio to npy.
//   build/bench/arrow/arrow_export_bench [rows=1000000] [dir=/tmp/mapfw-arrow-bench] [rounds=3] [keep]
// Shards of random valid rows (blocks of 8192, 262,144 rows per shard) are
// written to DIR/shards once and reused; the outputs are removed after each
// run, the shards too unless "keep" is given.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "mapfw/arrow/trainer_schemas.hpp"
#include "mapfw/core/rng.hpp"
#include "mapfw/tokens/npy_export.hpp"
#include "mapfw/tokens/shard.hpp"

namespace {

using namespace mapfw;
namespace fs = std::filesystem;

std::vector<std::string> make_shards(const fs::path& dir, uint64_t rows) {
  constexpr uint64_t kPerShard = 262144;
  fs::create_directories(dir);
  std::vector<std::string> files;
  Rng rng(1);
  tokens::Observation o, x;
  for (uint64_t first = 0, s = 0; first < rows; first += kPerShard, ++s) {
    const std::string path = (dir / ("shard-" + std::to_string(1000 + s) + ".mapfw")).string();
    const uint64_t n = std::min(kPerShard, rows - first);
    files.push_back(path);
    if (fs::exists(path) && tokens::ShardReader(path).rows() == n) continue;
    tokens::ShardWriter w(path);
    const uint32_t e = w.add_episode({"bench/a32/s0", "bench", 1, 0, 32, static_cast<uint32_t>(n / 32), 0});
    for (uint64_t r = 0; r < n; ++r) {
      for (auto& t : o) t = static_cast<uint8_t>(rng.below(tokens::kVocabSize));
      for (auto& t : x) t = static_cast<uint8_t>(rng.below(tokens::kVocabSize));
      w.add_row(o, x, static_cast<uint8_t>(rng.below(5)), e, static_cast<uint16_t>(r % 32), static_cast<uint16_t>(r / 32));
    }
    w.close();
  }
  return files;
}

double cpu_now() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// (wall seconds, CPU seconds) of f().
std::pair<double, double> seconds_of(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = cpu_now();
  f();
  return {std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), cpu_now() - c0};
}

}  // namespace

int main(int argc, char** argv) {
  const uint64_t rows = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1000000;
  const fs::path dir = argc > 2 ? argv[2] : "/tmp/mapfw-arrow-bench";
  const int rounds = argc > 3 ? std::max(1, std::atoi(argv[3])) : 3;
  const bool keep = argc > 4 && std::string(argv[4]) == "keep";
  std::printf("writing %llu rows of shards to %s ...\n", static_cast<unsigned long long>(rows), (dir / "shards").c_str());
  const auto shards = make_shards(dir / "shards", rows);
  struct Format {
    const char* name;
    std::function<void(const fs::path&)> run;
    double best = 1e30, best_cpu = 1e30;
  };
  std::vector<Format> formats = {
      {"npy (baseline)", [&](const fs::path& out) { tokens::export_npy(shards, out.string()); }},
      {"arrow mapf-world",
       [&](const fs::path& out) {
         arrow::ArrowExportOptions o;
         o.out_dir = out.string();
         arrow::export_arrow(shards, o);
       }},
      {"arrow mapf-gpt",
       [&](const fs::path& out) {
         arrow::ArrowExportOptions o;
         o.schema = arrow::TrainerSchema::MapfGpt;
         o.out_dir = out.string();
         arrow::export_arrow(shards, o);
       }},
  };
  for (int round = 0; round < rounds; ++round) {
    for (auto& f : formats) {
      const fs::path out = dir / "out";
      fs::remove_all(out);
      const auto [wall, cpu] = seconds_of([&] { f.run(out); });
      f.best = std::min(f.best, wall);
      f.best_cpu = std::min(f.best_cpu, cpu);
      fs::remove_all(out);
      std::printf("  round %d %-18s %.2f s wall, %.2f s CPU\n", round + 1, f.name, wall, cpu);
    }
  }
  std::printf("\n%-18s %9s %12s %8s %9s %14s %8s\n", "format", "wall s", "rows/s", "vs npy", "CPU s", "rows/CPU-s",
              "vs npy");
  for (const auto& f : formats) {
    std::printf("%-18s %9.2f %12.0f %7.2fx %9.2f %14.0f %7.2fx\n", f.name, f.best, rows / f.best,
                formats[0].best / f.best, f.best_cpu, rows / f.best_cpu, formats[0].best_cpu / f.best_cpu);
  }
  if (!keep) fs::remove_all(dir / "shards");
  return 0;
}
