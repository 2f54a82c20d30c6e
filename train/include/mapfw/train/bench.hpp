#pragma once
// The trainer's throughput benchmark (`mapfw bench train`, `mapfw-train bench`): samples per
// process CPU-second and per wall-second of optimizer steps under several settings, measured
// in one run, the settings alternating round by round so that the machine's load falls on all
// of them alike, with each setting's ratio to the first one. Rows come from memory (read once
// before any timing), so the figures are the step's own: batch building, forward, backward,
// optimizer.
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "mapfw/train/rows.hpp"
#include "mapfw/train/trainer.hpp"

namespace mapfw::train {

// A setting is a list of trainer options applied over the bench's base configuration
// (the `models/tiny` command: lr 1e-3, warm-up 50, dropout 0, seed 1337).
struct BenchSetting {
  std::string name;
  std::vector<std::string> args;  // e.g. {"--micro-batch", "32", "--precision", "fp32"}
};

// The settings of the committed `models/tiny` run (micro-batch 32, one thread, fp32).
BenchSetting bench_old_setting();
// The faster CPU settings (docs/training.md, "Measured speed").
BenchSetting bench_new_setting();

struct TrainBenchOptions {
  std::vector<std::string> models = {"tiny", "small"};
  std::vector<BenchSetting> settings;  // empty: old, new
  // Timed samples per setting, model and round (at least one optimizer step); 0: 2,048 for
  // tiny, 256 for small and base.
  int64_t samples = 0;
  int rounds = 2;
  int profile_steps = 0;  // > 0: that many profiled steps per setting afterwards (self time by operator)
};

struct TrainBenchRow {
  std::string model, setting;
  int64_t samples = 0;  // timed, over all rounds
  double cpu_seconds = 0, wall_seconds = 0;
  PhaseSeconds phases;
  double per_cpu_second() const { return samples / std::max(1e-12, cpu_seconds); }
  double per_wall_second() const { return samples / std::max(1e-12, wall_seconds); }
};

// Parses "NAME:--opt value --opt2 value2" (a setting on the command line).
// Throws std::invalid_argument naming the text.
BenchSetting parse_bench_setting(const std::string& text);

// Runs the benchmark on `rows` (cycled), printing one line per measurement and a table per
// model to `out`; returns one row per (model, setting). Throws std::invalid_argument on a
// bad setting (naming it).
std::vector<TrainBenchRow> run_train_bench(const TrainBenchOptions& options, const std::vector<Row>& rows,
                                           std::ostream& out);

// `mapfw-train bench ARGS`: parses ARGS (--help lists them), collects the rows (--shards, or
// instances that LaCAM* solves on the spot) and runs. Returns the exit code.
int train_bench_main(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace mapfw::train
