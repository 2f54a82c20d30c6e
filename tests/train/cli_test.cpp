// End to end through the real binaries: `mapfw-train` (and `mapfw train` where the
// app is built) on shard files, resume, and a refused corrupt shard.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "mapfw/arrow/trainer_schemas.hpp"
#include "mapfw/model/weights.hpp"
#include "mapfw/tokens/shard.hpp"
#include "cli_runner.hpp"
#include "test_rows.hpp"

namespace mapfw::train {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) { return mapfw::test::fresh_temp_dir("train-cli-" + name); }

// A shard of `rows` random rows (one episode) in blocks of 32.
void write_shard(const fs::path& path, size_t rows, uint64_t seed) {
  testing::write_shard(path.string(), testing::random_rows(rows, seed), 32);
}

using mapfw::test::CommandResult;
using mapfw::test::read_file_bytes;
using mapfw::test::run_shell;

const std::string kTrainer = std::string(MAPFW_BINARY_DIR) + "/train/mapfw-train";

TEST(TrainCli, TrainsResumesAndExports) {
  const auto dir = fresh_dir("run");
  write_shard(dir / "train.mapfw", 200, 1);
  write_shard(dir / "val.mapfw", 40, 2);
  const std::string common = " --model tiny --shards " + (dir / "train.mapfw").string() + " --val-shards " +
                             (dir / "val.mapfw").string() +
                             " --micro-batch 8 --accumulation 2 --warmup 2 --eval-every 2 --eval-batches 2"
                             " --log-every 1 --checkpoint-every 2 --dropout 0 --out " + (dir / "out").string();
  const CommandResult first = run_shell(kTrainer + common + " --steps 3");
  ASSERT_EQ(first.code, 0) << first.out;
  const auto out = dir / "out";
  for (const char* file : {"train.log", "metrics.csv", "last.ckpt", "best.ckpt", "best.mfw", "model.mfw"}) {
    EXPECT_TRUE(fs::exists(out / file)) << file;
  }
  const auto log = read_file_bytes(out / "train.log");
  EXPECT_NE(log.find("samples/s"), std::string::npos) << log;
  EXPECT_NE(log.find("eval step 2"), std::string::npos) << log;
  EXPECT_NE(log.find("action acc"), std::string::npos) << log;
  EXPECT_EQ(model::read_weights((out / "model.mfw").string()).config(), model::ModelConfig::tiny());

  // A trainer killed after its step-3 checkpoint: one more full row and a half-written one in
  // metrics.csv, their log lines and a half line in train.log. The resumed run cuts them.
  {
    std::ofstream metrics(out / "metrics.csv", std::ios::app), log(out / "train.log", std::ios::app);
    metrics << "4,64,77777.7,0.5,0.5,0.5,0.001,1.0,10.0,,,,,\n5,80,1";
    log << "step 4/9 | stale line of the killed run\neval step 4 | stale eval line\nstep 5/9 | half";
  }
  const CommandResult second = run_shell(kTrainer + common + " --steps 5 --resume");
  ASSERT_EQ(second.code, 0) << second.out;
  const auto resumed = read_file_bytes(out / "train.log");
  EXPECT_NE(resumed.find("resumed"), std::string::npos);
  EXPECT_NE(resumed.find("step 5/5"), std::string::npos) << resumed;
  EXPECT_EQ(resumed.find("stale"), std::string::npos) << resumed;
  EXPECT_EQ(resumed.find("half"), std::string::npos) << resumed;
  // The resumed run's opening lines (said before the checkpoint is read) reach the log too.
  size_t openings = 0;
  for (size_t at = resumed.find("mapfw train: model tiny"); at != std::string::npos;
       at = resumed.find("mapfw train: model tiny", at + 1)) {
    ++openings;
  }
  EXPECT_EQ(openings, 2u) << resumed;
  EXPECT_NE(model::read_weights((out / "model.mfw").string()).metadata.find("\"steps\":5"), std::string::npos);
  // metrics.csv: the header, then steps 1..5 once each, every row with all 14 columns.
  std::istringstream metrics(read_file_bytes(out / "metrics.csv"));
  std::string line;
  ASSERT_TRUE(std::getline(metrics, line));
  EXPECT_EQ(line.rfind("step,samples,", 0), 0u) << line;
  for (int step = 1; step <= 5; ++step) {
    ASSERT_TRUE(std::getline(metrics, line)) << "no row for step " << step;
    EXPECT_EQ(line.rfind(std::to_string(step) + ",", 0), 0u) << line;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 13) << line;
    EXPECT_EQ(line.find("77777"), std::string::npos) << "the killed run's row survived: " << line;
  }
  EXPECT_FALSE(std::getline(metrics, line)) << "extra row: " << line;
}

// metrics.csv without its clock columns (seconds, samples_per_s).
std::vector<std::string> metrics_without_clock(const fs::path& path) {
  std::vector<std::string> lines;
  std::istringstream in(read_file_bytes(path));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::istringstream cols(line);
    for (std::string cell; std::getline(cols, cell, ',');) cells.push_back(cell);
    std::string kept;
    for (size_t c = 0; c < cells.size(); ++c)
      if (c != 2 && c != 8) kept += cells[c] + ",";
    lines.push_back(kept);
  }
  return lines;
}

TEST(TrainCli, ArrowDatasetTrainsAsItsShards) {
  // The same rows as shards (blocks of 32) and as a MAPF-World Arrow export (files of
  // 32): the trainer sees the same rows in the same order, so every logged loss,
  // learning rate, gradient norm and validation figure is the same.
  const auto dir = fresh_dir("arrow");
  write_shard(dir / "train.mapfw", 200, 3);
  write_shard(dir / "val.mapfw", 64, 4);
  for (const char* name : {"train", "val"}) {
    arrow::ArrowExportOptions o;
    o.out_dir = (dir / (std::string(name) + "-arrow")).string();
    o.rows_per_file = 32;
    o.split = arrow::parse_split(name);  // the held-out export declares "val" (val.json)
    arrow::export_arrow({(dir / (std::string(name) + ".mapfw")).string()}, o);
  }
  const std::string common = " --model tiny --micro-batch 8 --accumulation 2 --warmup 1 --eval-every 2 --eval-batches 2"
                             " --log-every 1 --checkpoint-every 100 --dropout 0 --threads 1 --steps 4";
  const CommandResult shards = run_shell(kTrainer + common + " --shards " + (dir / "train.mapfw").string() +
                                         " --val-shards " + (dir / "val.mapfw").string() + " --out " + (dir / "a").string());
  ASSERT_EQ(shards.code, 0) << shards.out;
  const CommandResult arrow = run_shell(kTrainer + common + " --shards " + (dir / "train-arrow").string() +
                                        " --val-shards " + (dir / "val-arrow" / "val.json").string() + " --out " +
                                        (dir / "b").string());
  ASSERT_EQ(arrow.code, 0) << arrow.out;
  // Each manifest is read as the split it declares: training rows are no held-out rows.
  const CommandResult swapped = run_shell(kTrainer + common + " --shards " + (dir / "train-arrow").string() +
                                          " --val-shards " + (dir / "train-arrow" / "train.json").string() + " --out " +
                                          (dir / "c").string());
  EXPECT_NE(swapped.code, 0);
  EXPECT_NE(swapped.out.find("field 'split': the manifest declares 'train' and is read as 'val'"), std::string::npos)
      << swapped.out;
  EXPECT_NE(read_file_bytes(dir / "b" / "train.log").find("7 Arrow file(s), 200 rows"), std::string::npos)
      << read_file_bytes(dir / "b" / "train.log");
  const auto a = metrics_without_clock(dir / "a" / "metrics.csv"), b = metrics_without_clock(dir / "b" / "metrics.csv");
  ASSERT_EQ(a.size(), 5u);  // header + 4 steps
  EXPECT_EQ(a, b);
}

TEST(TrainCli, CorruptShardAndBadOptionsFailClearly) {
  const auto dir = fresh_dir("bad");
  const auto shard = dir / "train.mapfw";
  write_shard(shard, 100, 3);
  fs::resize_file(shard, fs::file_size(shard) - 9);
  const std::string common = " --model tiny --micro-batch 8 --accumulation 1 --steps 2 --out " + (dir / "out").string();
  const CommandResult corrupt = run_shell(kTrainer + common + " --shards " + shard.string() + " --val-shards " + shard.string());
  EXPECT_EQ(corrupt.code, 2) << corrupt.out;
  EXPECT_NE(corrupt.out.find("train.mapfw"), std::string::npos) << corrupt.out;
  const CommandResult huge = run_shell(kTrainer + " --out x --model huge");
  EXPECT_NE(huge.code, 0);
  EXPECT_NE(huge.out.find("--model"), std::string::npos) << huge.out;
  const CommandResult help = run_shell(kTrainer + " --help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--stream-ratio"), std::string::npos) << help.out;
}

// The figures after "eval step N | " (or "eval PATH | ") of the last such line of `text`.
std::string last_eval_figures(const std::string& text, const std::string& opening) {
  const size_t at = text.rfind(opening);
  if (at == std::string::npos) return "";
  const size_t bar = text.find(" | ", at);
  return text.substr(bar + 3, text.find('\n', bar) - bar - 3);
}

TEST(TrainCli, EvalOnlyEvaluatesAWeightFileOnTheRunsHeldOutRowsAndWritesNothing) {
  const auto dir = fresh_dir("eval-only");
  write_shard(dir / "train.mapfw", 200, 5);
  write_shard(dir / "val.mapfw", 40, 6);
  const std::string data = " --model tiny --micro-batch 8 --eval-batches 2 --dropout 0 --threads 1 --val-shards " +
                           (dir / "val.mapfw").string();
  const CommandResult trained =
      run_shell(kTrainer + data + " --shards " + (dir / "train.mapfw").string() +
                " --accumulation 2 --warmup 1 --steps 3 --eval-every 3 --log-every 1 --seed 7 --out " + (dir / "run").string());
  ASSERT_EQ(trained.code, 0) << trained.out;
  const std::string at_the_end = last_eval_figures(trained.out, "eval step 3");
  ASSERT_NE(at_the_end.find("16 held-out rows"), std::string::npos) << trained.out;

  // The exported weights on the same held-out rows give the run's last figures, digit for
  // digit, whatever --seed says: the held-out rows do not depend on the run's seed.
  const std::string weights = (dir / "run" / "model.mfw").string();
  for (const char* seed : {"7", "99"}) {
    const CommandResult eval = run_shell(kTrainer + data + " --eval-only --init " + weights + " --seed " + seed +
                                         " --out " + (dir / "not-written").string());
    ASSERT_EQ(eval.code, 0) << eval.out;
    EXPECT_EQ(last_eval_figures(eval.out, "eval " + weights), at_the_end) << eval.out;
    EXPECT_NE(eval.out.find("mapfw-train: evaluated " + weights + " on 16 held-out rows"), std::string::npos) << eval.out;
  }
  EXPECT_FALSE(fs::exists(dir / "not-written")) << "--eval-only wrote run files";

  // More rows asked for than the held-out shards hold: each row counts once.
  const CommandResult all = run_shell(kTrainer + data + " --eval-only --init " + weights + " --val-rows 1000");
  ASSERT_EQ(all.code, 0) << all.out;
  EXPECT_NE(all.out.find("hold 40 rows, fewer than the 1000 asked for"), std::string::npos) << all.out;
  EXPECT_NE(last_eval_figures(all.out, "eval " + weights).find("| 40 held-out rows"), std::string::npos) << all.out;

  const CommandResult no_init = run_shell(kTrainer + data + " --eval-only");
  EXPECT_NE(no_init.code, 0);
  EXPECT_NE(no_init.out.find("--eval-only needs --init"), std::string::npos) << no_init.out;
  const CommandResult missing = run_shell(kTrainer + data + " --eval-only --init " + (dir / "absent.mfw").string());
  EXPECT_NE(missing.code, 0);
  EXPECT_NE(missing.out.find("absent.mfw"), std::string::npos) << missing.out;
}

TEST(TrainCli, MapfwTrainCommandIsRegistered) {
  const std::string app = std::string(MAPFW_BINARY_DIR) + "/app/mapfw";
  if (!fs::exists(app)) GTEST_SKIP() << "the mapfw app is not part of this build";
  const auto dir = fresh_dir("app");
  const auto help = mapfw::test::run_mapfw("train --help");
  ASSERT_EQ(help.code, 0) << help.out;
  EXPECT_NE(help.out.find("--micro-batch"), std::string::npos);
  write_shard(dir / "train.mapfw", 40, 4);
  const auto shard = (dir / "train.mapfw").string();
  const auto trained = mapfw::test::run_mapfw("train --model tiny --shards " + shard + " --val-shards " + shard +
                                              " --micro-batch 8 --accumulation 1 --steps 2 --eval-batches 1 --out " +
                                              (dir / "out").string());
  ASSERT_EQ(trained.code, 0) << trained.out;
  EXPECT_NE(trained.out.find(": 2 steps, "), std::string::npos) << trained.out;
  EXPECT_TRUE(fs::exists(dir / "out" / "model.mfw"));
}

}  // namespace
}  // namespace mapfw::train
