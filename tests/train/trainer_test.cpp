// The trainer through its torch-free interface: schedule, a step lowering the
// loss, exact resume, export + engine load, and refusal of bad data.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "mapfw/arrow/trainer_schemas.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/model/engine.hpp"
#include "mapfw/model/weights.hpp"
#include "mapfw/tokens/shard.hpp"
#include "mapfw/train/bench.hpp"
#include "mapfw/train/host_batch.hpp"
#include "mapfw/train/options.hpp"
#include "mapfw/train/shard_source.hpp"
#include "mapfw/train/trainer.hpp"
#include "cli_runner.hpp"
#include "test_rows.hpp"

namespace mapfw::train {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) { return mapfw::test::fresh_temp_dir("train-" + name); }

TrainConfig tiny_config() {
  TrainConfig c;
  c.model_size = "tiny";
  c.dropout = 0.0;
  c.micro_batch = 8;
  c.accumulation = 2;
  c.warmup_steps = 0;
  c.lr = 1e-3;
  c.max_steps = 100;
  c.threads = 1;
  c.device = "cpu";
  c.seed = 5;
  return c;
}

std::unique_ptr<RowSource> memory_rows(size_t n, uint64_t seed) {
  return std::make_unique<MemoryRowSource>(testing::random_rows(n, seed));
}

using testing::write_shard;

TEST(TrainSchedule, WarmupThenCosineToTheFloor) {
  TrainConfig c;
  c.lr = 6e-4;
  c.min_lr = 6e-5;
  c.warmup_steps = 100;
  EXPECT_NEAR(learning_rate(c, 0, 1000), 6e-6, 1e-12);
  EXPECT_NEAR(learning_rate(c, 49, 1000), 3e-4, 1e-12);
  EXPECT_NEAR(learning_rate(c, 100, 1000), 6e-4, 1e-12);
  EXPECT_NEAR(learning_rate(c, 550, 1000), 0.5 * (6e-4 + 6e-5), 1e-12);  // half way down the cosine
  EXPECT_NEAR(learning_rate(c, 1000, 1000), 6e-5, 1e-12);
  EXPECT_NEAR(learning_rate(c, 5000, 1000), 6e-5, 1e-12);
  for (int64_t s = 101; s < 1000; ++s) EXPECT_LE(learning_rate(c, s, 1000), learning_rate(c, s - 1, 1000));
}

TEST(Trainer, OneStepLowersTheLossOnAFixedBatch) {
  auto c = tiny_config();
  c.accumulation = 1;
  c.micro_batch = 16;
  Trainer trainer(c, memory_rows(16, 1), nullptr, nullptr);  // 16 rows: every step sees the same batch
  const double before = trainer.peek_loss();
  const auto stats = trainer.step();
  const double after = trainer.peek_loss();
  EXPECT_EQ(stats.step, 1);
  EXPECT_NEAR(stats.loss, before, 1e-4);  // no dropout: the step's loss is the peeked one
  EXPECT_LT(after, before - 1e-3) << "before " << before << " after " << after;
  EXPECT_GT(stats.grad_norm, 0.0);
}

TEST(Trainer, ResumeGivesTheSameNextLoss) {
  const auto dir = fresh_dir("resume");
  auto c = tiny_config();
  c.dropout = 0.1;  // the dropout generator's state must travel with the checkpoint, too
  c.history_dropout = 0.5;  // and the rows whose history is blanked follow the sample count
  c.wait_history = 0.5;     // as do the rows given a history of waits
  c.out_dir = dir.string();
  Trainer first(c, memory_rows(40, 2), nullptr, nullptr);
  for (int i = 0; i < 3; ++i) first.step();
  first.save_checkpoint((dir / "mid.ckpt").string());
  const auto expected = first.step();

  auto other = c;
  other.seed = 999;  // another init: everything must come from the checkpoint
  Trainer second(other, memory_rows(40, 2), nullptr, nullptr);
  second.load_checkpoint((dir / "mid.ckpt").string());
  EXPECT_EQ(second.steps_done(), 3);
  EXPECT_EQ(second.samples_seen(), 3 * 16);
  const auto resumed = second.step();
  EXPECT_DOUBLE_EQ(resumed.loss, expected.loss);
  EXPECT_DOUBLE_EQ(resumed.lr, expected.lr);
  EXPECT_DOUBLE_EQ(resumed.grad_norm, expected.grad_norm);
  EXPECT_DOUBLE_EQ(second.peek_loss(), first.peek_loss());
}

TEST(Trainer, AccumulatedMicroBatchesEqualOneLargeBatch) {
  // Two micro-batches of 8 accumulated against one batch of 16 over the same 16 rows. The
  // slow loss is a token-weighted mean per micro-batch, so the two are the same function
  // only when both halves hold the same rows: an 8-row source cycled gives exactly that.
  auto small = tiny_config();
  small.micro_batch = 8;
  small.accumulation = 2;
  auto large = small;
  large.micro_batch = 16;
  large.accumulation = 1;
  Trainer accumulated(small, memory_rows(8, 12), nullptr, nullptr);
  Trainer whole(large, memory_rows(8, 12), nullptr, nullptr);
  for (int i = 0; i < 2; ++i) {
    const auto a = accumulated.step(), b = whole.step();
    EXPECT_NEAR(a.loss, b.loss, 1e-5 * b.loss) << "step " << i;
    EXPECT_NEAR(a.grad_norm, b.grad_norm, 1e-4 * b.grad_norm) << "step " << i;
    EXPECT_DOUBLE_EQ(a.action_accuracy, b.action_accuracy) << "step " << i;
  }
  EXPECT_EQ(accumulated.samples_seen(), whole.samples_seen());
  EXPECT_NEAR(accumulated.peek_loss(), whole.peek_loss(), 1e-5 * whole.peek_loss());
}

TEST(Trainer, CpuBf16AutocastTrainsLikeFp32) {
  // bf16 matrix products on the CPU: the loss of the same batch agrees with fp32 to bf16's
  // resolution, a step still lowers it, and the weights (hence the export) stay float32.
  auto c = tiny_config();
  c.accumulation = 1;
  c.micro_batch = 16;
  auto b = c;
  b.precision = "bf16";
  Trainer fp32(c, memory_rows(16, 13), nullptr, nullptr);
  Trainer bf16(b, memory_rows(16, 13), nullptr, nullptr);
  const double before32 = fp32.peek_loss(), before16 = bf16.peek_loss();
  EXPECT_NEAR(before16, before32, 0.02 * before32);
  const auto step = bf16.step();
  EXPECT_NEAR(step.loss, before16, 1e-6 * before16);
  EXPECT_LT(bf16.peek_loss(), before16 - 1e-3);
  EXPECT_GT(step.phases.forward, 0.0);
  EXPECT_GT(step.phases.backward, 0.0);
  EXPECT_GT(step.phases.optimizer, 0.0);
  EXPECT_DOUBLE_EQ(bf16.phase_seconds().total(), step.phases.total());
  const auto dir = fresh_dir("bf16-export");
  bf16.export_weights((dir / "m.mfw").string());
  EXPECT_EQ(model::read_weights((dir / "m.mfw").string()).config(), model::ModelConfig::tiny());
}

// Its lists are core's comma lists: an empty item is refused naming the option, never
// dropped (before, "--shards a,,b" read a and b).
TEST(TrainBench, AnEmptyItemInAListIsRefusedNamingTheOption) {
  for (const auto& [option, value] : {std::pair{"--shards", "a.mapfw,,b.mapfw"}, {"--shards", "a.mapfw,"},
                                      {"--models", "tiny,"}, {"--models", ""}}) {
    std::ostringstream out, err;
    EXPECT_NE(train_bench_main({option, value}, out, err), 0) << option << " " << value;
    EXPECT_NE(err.str().find(std::string(option) + ": empty"), std::string::npos) << err.str();
  }
}

TEST(TrainBench, PrintsEverySettingWithItsRatio) {
  TrainBenchOptions o;
  o.models = {"tiny"};
  o.samples = 8;  // one optimizer step per setting
  o.rounds = 1;
  o.settings = {parse_bench_setting("a:--micro-batch 8 --precision fp32"),
                parse_bench_setting("b:--micro-batch 4 --accumulation 2 --precision bf16")};
  std::ostringstream out;
  const auto rows = run_train_bench(o, testing::random_rows(16, 14), out);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].setting, "a");
  EXPECT_EQ(rows[1].setting, "b");
  for (const auto& r : rows) {
    EXPECT_EQ(r.samples, 8);
    EXPECT_GT(r.cpu_seconds, 0.0);
    EXPECT_GT(r.phases.forward, 0.0);
  }
  const std::string text = out.str();
  EXPECT_NE(text.find("model tiny"), std::string::npos) << text;
  EXPECT_NE(text.find("CPU ratio"), std::string::npos) << text;
  EXPECT_NE(text.find("1.00x"), std::string::npos) << text;  // the first setting against itself
  EXPECT_NE(text.find("--accumulation 2"), std::string::npos) << text;
  try {
    parse_bench_setting("c:--micro-bats 8");
    FAIL() << "an unknown option was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("setting 'c'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--micro-bats"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_bench_setting("no colon"), std::invalid_argument);
}

TEST(Trainer, CheckpointOfAnotherModelIsRefused) {
  const auto dir = fresh_dir("ckpt-mismatch");
  auto c = tiny_config();
  Trainer tiny(c, memory_rows(8, 3), nullptr, nullptr);
  tiny.save_checkpoint((dir / "tiny.ckpt").string());
  auto s = c;
  s.model_size = "small";
  Trainer small(s, memory_rows(8, 3), nullptr, nullptr);
  EXPECT_THROW(small.load_checkpoint((dir / "tiny.ckpt").string()), InputError);
  std::ofstream((dir / "junk.ckpt").string()) << "not a checkpoint";
  EXPECT_THROW(small.load_checkpoint((dir / "junk.ckpt").string()), InputError);
}

TEST(Trainer, ExportThenEngineLoadRoundTrip) {
  const auto dir = fresh_dir("export");
  auto c = tiny_config();
  Trainer trainer(c, memory_rows(32, 4), nullptr, nullptr);
  trainer.step();
  trainer.step();
  const auto path = (dir / "model.mfw").string();
  const std::string hash = trainer.export_weights(path);

  auto weights = std::make_shared<const model::Weights>(model::read_weights(path));
  EXPECT_EQ(weights->checksum(), hash);
  EXPECT_EQ(weights->config(), model::ModelConfig::tiny());
  EXPECT_NE(weights->metadata.find("\"steps\":2"), std::string::npos) << weights->metadata;

  // A trainer started from the file exports the very same tensors.
  auto again = c;
  again.init_weights = path;
  again.seed = 77;
  Trainer reloaded(again, memory_rows(32, 4), nullptr, nullptr);
  const auto path2 = (dir / "again.mfw").string();
  reloaded.export_weights(path2);
  const auto weights2 = model::read_weights(path2);
  for (const auto& spec : weights->specs()) {
    const auto a = weights->tensor(spec.name), b = weights2.tensor(spec.name);
    ASSERT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end())) << spec.name;
  }

  // The engine runs on the exported file and its actions follow the trained logits.
  model::Engine engine(weights, {.threads = 1});
  HostBatch host;
  assemble_batch(testing::random_rows(4, 9), host);
  std::vector<float> logits(4 * 5);
  engine.fast(host.tokens, logits);
  for (float v : logits) EXPECT_TRUE(std::isfinite(v));
}

TEST(TrainData, OutOfVocabularyRowIsRefused) {
  auto rows = testing::random_rows(4, 5);
  rows[2].next[17] = 67;
  HostBatch host;
  try {
    assemble_batch(rows, host, "rows.bin");
    FAIL() << "token 67 was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("rows.bin"), std::string::npos) << what;
    EXPECT_NE(what.find("row 2"), std::string::npos) << what;
    EXPECT_NE(what.find("vocabulary"), std::string::npos) << what;
  }
  rows = testing::random_rows(4, 5);
  rows[1].action = 5;
  EXPECT_THROW(assemble_batch(rows, host), InputError);
  // The trainer stops on such a row instead of training on it.
  auto bad = testing::random_rows(16, 6);
  bad[3].obs[0] = 90;
  Trainer trainer(tiny_config(), std::make_unique<MemoryRowSource>(bad), nullptr, nullptr);
  EXPECT_THROW(trainer.step(), InputError);
}

TEST(TrainData, ShardSourceReadsEveryRowOncePerEpochAndRestartsExactly) {
  const auto dir = fresh_dir("shards");
  const auto rows = testing::random_rows(100, 7);
  write_shard((dir / "a.mapfw").string(), std::vector<Row>(rows.begin(), rows.begin() + 60));
  write_shard((dir / "b.mapfw").string(), std::vector<Row>(rows.begin() + 60, rows.end()));
  ShardRowSource source({dir.string()}, 11);
  EXPECT_EQ(source.rows(), 100u);
  std::vector<Row> epoch(100);
  source.next(epoch);
  std::map<std::pair<tokens::Observation, uint8_t>, int> seen;
  for (const auto& r : epoch) ++seen[std::make_pair(r.obs, r.action)];
  for (const auto& r : rows) {
    const auto key = std::make_pair(r.obs, r.action);
    EXPECT_EQ(seen[key], 1);
  }
  bool shuffled = false;
  for (size_t i = 0; i < rows.size(); ++i) shuffled |= epoch[i].obs != rows[i].obs;
  EXPECT_TRUE(shuffled);

  // Continue into the next epoch, then replay from row 130 with a restarted source.
  std::vector<Row> tail(70);
  source.next(tail);
  ShardRowSource restarted({dir.string()}, 11);
  restarted.restart_at(130);
  std::vector<Row> again(40);
  restarted.next(again);
  for (size_t i = 0; i < 40; ++i) EXPECT_EQ(again[i].obs, tail[30 + i].obs) << i;
}

TEST(TrainData, ShardWindowsMixBlocksAndRestartExactly) {
  // 8 shards of 64 rows in blocks of 16 (32 blocks). Whatever the window, every row comes once
  // per epoch and a restarted source continues row for row; a window of several blocks mixes
  // them from the first rows on, where a window of one block (the old order) cannot.
  const auto dir = fresh_dir("windows");
  const auto rows = testing::random_rows(512, 21);
  std::map<tokens::Observation, size_t> block_of;
  for (size_t f = 0; f < 8; ++f) {
    const std::vector<Row> part(rows.begin() + f * 64, rows.begin() + (f + 1) * 64);
    write_shard((dir / ("s" + std::to_string(f) + ".mapfw")).string(), part, 16);
    for (size_t i = 0; i < part.size(); ++i) block_of[part[i].obs] = f * 4 + i / 16;
  }
  for (const uint64_t window : {uint64_t{1}, uint64_t{100}, uint64_t{128}, kDefaultShuffleWindowRows}) {
    SCOPED_TRACE("window " + std::to_string(window));
    ShardRowSource source({dir.string()}, 5, window);
    std::vector<Row> epochs(1024 + 300);
    source.next(epochs);
    for (size_t e = 0; e < 2; ++e) {
      std::map<tokens::Observation, int> seen;
      for (size_t i = e * 512; i < (e + 1) * 512; ++i) ++seen[epochs[i].obs];
      ASSERT_EQ(seen.size(), 512u);
      for (const auto& r : rows) EXPECT_EQ(seen[r.obs], 1);
    }
    std::set<size_t> first_blocks;
    for (size_t i = 0; i < 16; ++i) first_blocks.insert(block_of.at(epochs[i].obs));
    if (window < 32) {
      EXPECT_EQ(first_blocks.size(), 1u);
    } else {
      EXPECT_GE(first_blocks.size(), 4u);
    }
    for (const uint64_t at : {uint64_t{0}, uint64_t{97}, uint64_t{512}, uint64_t{1111}}) {
      ShardRowSource restarted({dir.string()}, 5, window);
      restarted.restart_at(at);
      std::vector<Row> again(epochs.size() - at);
      restarted.next(again);
      for (size_t i = 0; i < again.size(); ++i) ASSERT_EQ(again[i].obs, epochs[at + i].obs) << at << " + " << i;
    }
  }
}

TEST(TrainData, ArrowExportFeedsTheSameRowsAsItsShards) {
  // Blocks of 16 rows in the shards, files of 16 rows in the Arrow export: the same
  // blocks, so the same seeded order, row for row, across epochs and after a restart.
  const auto dir = fresh_dir("arrow");
  const auto rows = testing::random_rows(100, 9);
  write_shard((dir / "a.mapfw").string(), std::vector<Row>(rows.begin(), rows.begin() + 64));
  write_shard((dir / "b.mapfw").string(), std::vector<Row>(rows.begin() + 64, rows.end()));
  arrow::ArrowExportOptions o;
  o.out_dir = (dir / "arrow").string();
  o.rows_per_file = 16;
  ASSERT_EQ(arrow::export_arrow({(dir / "a.mapfw").string(), (dir / "b.mapfw").string()}, o).files.size(), 7u);
  ShardRowSource from_shards({(dir / "a.mapfw").string(), (dir / "b.mapfw").string()}, 3);
  ShardRowSource from_arrow({o.out_dir}, 3);  // the folder: its train.json
  EXPECT_EQ(from_arrow.rows(), 100u);
  EXPECT_EQ(from_arrow.describe(), "0 shard file(s), 7 Arrow file(s), 100 rows");
  std::vector<Row> a(250), b(250);
  from_shards.next(a);
  from_arrow.next(b);
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].obs, b[i].obs) << i;
    ASSERT_EQ(a[i].next, b[i].next) << i;
    ASSERT_EQ(a[i].action, b[i].action) << i;
  }
  ShardRowSource restarted({o.out_dir + "/train.json"}, 3);
  restarted.restart_at(170);
  std::vector<Row> again(80);
  restarted.next(again);
  for (size_t i = 0; i < again.size(); ++i) ASSERT_EQ(again[i].obs, a[170 + i].obs) << i;
}

TEST(TrainData, BadArrowInputIsRefusedNamingTheFile) {
  const auto dir = fresh_dir("arrow-bad");
  write_shard((dir / "a.mapfw").string(), testing::random_rows(20, 10));
  arrow::ArrowExportOptions o;
  o.schema = arrow::TrainerSchema::MapfGpt;  // no next_obs: not trainable
  o.out_dir = (dir / "gpt").string();
  arrow::export_arrow({(dir / "a.mapfw").string()}, o);
  try {
    ShardRowSource source({o.out_dir}, 1);
    FAIL() << "a MAPF-GPT dataset was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("chunk_0_part_00000.arrow"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no next_obs"), std::string::npos) << e.what();
  }
  fs::create_directories(dir / "empty");
  EXPECT_THROW(ShardRowSource({(dir / "empty").string()}, 1), InputError);
}

TEST(TrainData, CorruptShardIsRefusedNamingTheFile) {
  const auto dir = fresh_dir("corrupt");
  const auto path = (dir / "bad.mapfw").string();
  write_shard(path, testing::random_rows(64, 8), 16);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(path) / 3));
    f.put('\x7f');
  }
  try {
    ShardRowSource source({path}, 1);
    std::vector<Row> rows(64);
    source.next(rows);
    FAIL() << "a corrupt shard was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.mapfw"), std::string::npos) << e.what();
  }
  fs::resize_file(path, fs::file_size(path) / 2);
  EXPECT_THROW(ShardRowSource({path}, 1), InputError);
  EXPECT_THROW(ShardRowSource({(dir / "missing.mapfw").string()}, 1), InputError);
}

TEST(TrainData, MixedSourceFollowsTheRatioAndRestartsExactly) {
  auto tagged = [](uint8_t action) {
    std::vector<Row> rows(1);
    rows[0].action = action;
    return std::make_unique<MemoryRowSource>(rows);
  };
  MixedRowSource mix(tagged(1), tagged(2), 0.25, 3, 8);
  std::vector<Row> rows(8000);
  mix.next(rows);
  double from_a = 0;
  for (const auto& r : rows) from_a += r.action == 1;
  EXPECT_NEAR(from_a / rows.size(), 0.25, 0.05);

  // Memory sources with distinct rows: a restart reproduces the continuation.
  MixedRowSource run(memory_rows(50, 1), memory_rows(50, 2), 0.5, 9, 4);
  std::vector<Row> head(37), tail(20);
  run.next(head);
  run.next(tail);
  MixedRowSource restarted(memory_rows(50, 1), memory_rows(50, 2), 0.5, 9, 4);
  restarted.restart_at(37);
  std::vector<Row> again(20);
  restarted.next(again);
  for (size_t i = 0; i < 20; ++i) EXPECT_EQ(again[i].obs, tail[i].obs) << i;
}

TEST(TrainData, HistoryDropoutBlanksOnlyTheObserversHistoryOfAShareOfRowsByPosition) {
  using namespace mapfw::tokens;
  const std::vector<Row> original = testing::random_rows(4000, 21);
  std::vector<Row> rows = original;
  drop_own_history(rows, 0.5, 77, 1000);
  size_t dropped = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    bool blank = true;
    for (int h = 0; h < kHistoryLen; ++h) blank = blank && rows[i].obs[block_pos(0, kOffHistory + h)] == kTokNoAction;
    const bool was_blank = [&] {
      for (int h = 0; h < kHistoryLen; ++h)
        if (original[i].obs[block_pos(0, kOffHistory + h)] != kTokNoAction) return false;
      return true;
    }();
    if (blank && !was_blank) ++dropped;
    // Everything but the observer's five history tokens of o_t is untouched, o_{t+1} and the action too.
    for (int p = 0; p < kSeqLen; ++p) {
      if (p >= block_pos(0, kOffHistory) && p < block_pos(0, kOffHistory + kHistoryLen)) continue;
      ASSERT_EQ(rows[i].obs[p], original[i].obs[p]) << "row " << i << " position " << p;
    }
    ASSERT_EQ(rows[i].next, original[i].next) << i;
    ASSERT_EQ(rows[i].action, original[i].action) << i;
    if (!blank) {
      ASSERT_EQ(rows[i].obs, original[i].obs) << i;
    }
  }
  EXPECT_NEAR(static_cast<double>(dropped) / rows.size(), 0.5, 0.04);

  // The choice is by row position: the same rows dropped in two halves as in one call.
  std::vector<Row> halves = original;
  drop_own_history(std::span<Row>(halves).first(1500), 0.5, 77, 1000);
  drop_own_history(std::span<Row>(halves).subspan(1500), 0.5, 77, 2500);
  for (size_t i = 0; i < rows.size(); ++i) ASSERT_EQ(halves[i].obs, rows[i].obs) << i;
  // Another seed drops other rows; 0 drops none, 1 drops all.
  std::vector<Row> other = original;
  drop_own_history(other, 0.5, 78, 1000);
  size_t differ = 0;
  for (size_t i = 0; i < rows.size(); ++i) differ += other[i].obs != rows[i].obs;
  EXPECT_GT(differ, rows.size() / 4);
  std::vector<Row> none = original, all = original;
  drop_own_history(none, 0.0, 77, 0);
  drop_own_history(all, 1.0, 77, 0);
  for (size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(none[i].obs, original[i].obs);
    for (int h = 0; h < kHistoryLen; ++h) ASSERT_EQ(all[i].obs[block_pos(0, kOffHistory + h)], kTokNoAction);
  }
}

TEST(TrainData, WaitHistoryGoesOnlyToLoneMovingRowsAwayFromTheGoal) {
  using namespace mapfw::tokens;
  std::vector<Row> original = testing::random_rows(6000, 31);
  // random_rows fills 1..13 slots: make a third of the rows lone and some of those at the goal.
  for (size_t i = 0; i < original.size(); i += 3) {
    for (int p = block_pos(1, 0); p < kAgentsEnd; ++p) original[i].obs[p] = kTokPad;
    if (i % 9 == 0) {
      original[i].obs[block_pos(0, kOffGoalRow)] = kTokValueZero;
      original[i].obs[block_pos(0, kOffGoalCol)] = kTokValueZero;
    }
  }
  std::vector<Row> rows = original;
  add_wait_history(rows, 0.5, 5, 0);
  size_t eligible = 0, changed = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    const Observation& o = original[i].obs;
    const bool lone = o[block_pos(1, kOffRelRow)] == kTokPad;
    const bool at_goal = o[block_pos(0, kOffGoalRow)] == kTokValueZero && o[block_pos(0, kOffGoalCol)] == kTokValueZero;
    const bool ok = lone && !at_goal && original[i].action != 0;
    eligible += ok;
    ASSERT_EQ(rows[i].next, original[i].next);
    ASSERT_EQ(rows[i].action, original[i].action);
    if (rows[i].obs == o) continue;
    ASSERT_TRUE(ok) << "row " << i << " is not a lone moving row away from its goal";
    ++changed;
    // Only the newest history tokens changed, each to `w`, the waits ending at the newest.
    int waits = 0;
    for (int p = 0; p < kSeqLen; ++p) {
      const bool history = p >= block_pos(0, kOffHistory) && p < block_pos(0, kOffHistory + kHistoryLen);
      if (!history) {
        ASSERT_EQ(rows[i].obs[p], o[p]) << i << " " << p;
      }
    }
    for (int j = kHistoryLen - 1; j >= 0 && rows[i].obs[block_pos(0, kOffHistory + j)] == action_token(0); --j) ++waits;
    ASSERT_GE(waits, 1);
    for (int j = 0; j < kHistoryLen - waits; ++j) {
      ASSERT_EQ(rows[i].obs[block_pos(0, kOffHistory + j)], o[block_pos(0, kOffHistory + j)]) << i;
    }
  }
  ASSERT_GT(eligible, 1000u);
  EXPECT_NEAR(static_cast<double>(changed) / eligible, 0.5, 0.06);  // a row already ending in `w` may look unchanged
  std::vector<Row> again = original;
  add_wait_history(std::span<Row>(again).first(2500), 0.5, 5, 0);
  add_wait_history(std::span<Row>(again).subspan(2500), 0.5, 5, 2500);
  for (size_t i = 0; i < rows.size(); ++i) ASSERT_EQ(again[i].obs, rows[i].obs) << i;
}

// The trainer's batches get it: the same init and rows, every history blanked, another loss.
TEST(Trainer, HistoryDropoutReachesTheTrainingBatches) {
  auto c = tiny_config();
  Trainer plain(c, memory_rows(40, 2), nullptr, nullptr);
  c.history_dropout = 1.0;
  Trainer blanked(c, memory_rows(40, 2), nullptr, nullptr);
  EXPECT_NE(plain.peek_loss(), blanked.peek_loss());
}

TEST(TrainOptions, ParseAndRefuse) {
  TrainConfig c;
  parse_train_args({"--out", "x", "--model=tiny", "--steps", "12", "--shards", "a,b", "--shards", "c", "--resume",
                    "--lr", "1e-3"},
                   c);
  EXPECT_EQ(c.out_dir, "x");
  EXPECT_EQ(c.model_size, "tiny");
  EXPECT_EQ(c.max_steps, 12);
  EXPECT_EQ(c.shards, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_TRUE(c.resume);
  EXPECT_DOUBLE_EQ(c.lr, 1e-3);
  TrainConfig d;
  EXPECT_THROW(parse_train_args({"--out", "x", "--bogus", "1"}, d), std::invalid_argument);
  EXPECT_THROW(parse_train_args({"--out", "x", "--steps", "ten"}, d), std::invalid_argument);
  EXPECT_THROW(parse_train_args({"--out", "x", "--model", "huge"}, d), std::invalid_argument);
  EXPECT_THROW(parse_train_args({"--steps", "3"}, d), std::invalid_argument);  // no --out
  EXPECT_THROW(parse_train_args({"--out", "x", "--shards", "a,,b"}, d), std::invalid_argument);  // never a dropped item
  EXPECT_THROW(parse_train_args({"--out", "x", "--history-dropout", "1.5"}, d), std::invalid_argument);
  EXPECT_THROW(parse_train_args({"--out", "x", "--wait-history", "-0.1"}, d), std::invalid_argument);
  TrainConfig h;
  parse_train_args({"--out", "x", "--history-dropout", "0.5"}, h);
  EXPECT_DOUBLE_EQ(h.history_dropout, 0.5);
  EXPECT_NE(train_usage("mapfw-train").find("--micro-batch"), std::string::npos);
}

}  // namespace
}  // namespace mapfw::train
