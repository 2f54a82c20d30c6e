// The committed checkpoint (models/tiny) through the real binary: it loads, its hash is the
// one models/tiny/README.md names, and it has learnt something -- on four evaluation maps it
// gets most agents home, where a freshly initialised network of the same size gets none.
// (Thresholds are far from the measured values, 0.688 against 0.0, so numeric noise in the
// engine cannot flip them; a broken weight file, loader or engine can.)
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <vector>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace {

// The episodes of a JSON-lines file by (map, agents, seed): their outcome fields.
std::map<std::string, std::string> outcomes(const std::string& jsonl) {
  std::map<std::string, std::string> out;
  std::ifstream in(jsonl);
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    const std::string key = j.at("solver").get<std::string>() + " " + j.at("map").get<std::string>() + " " +
                            std::to_string(j.at("agents").get<int>()) + " " + std::to_string(j.at("seed").get<int>());
    out[key] = j.at("csr").dump() + " " + j.at("isr").dump() + " " + j.at("soc").dump() + " " +
               j.at("makespan").dump() + " " + j.at("steps").dump();
  }
  return out;
}

// Every episode of a JSON-lines file, in order.
std::vector<nlohmann::json> episodes(const std::string& jsonl) {
  std::vector<nlohmann::json> out;
  std::ifstream in(jsonl);
  for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
  return out;
}

double mean_isr(const std::string& jsonl) {
  const auto eps = episodes(jsonl);
  EXPECT_EQ(eps.size(), 4u) << jsonl;
  double sum = 0;
  for (const auto& e : eps) sum += e.at("isr").get<double>();
  return eps.empty() ? 0 : sum / static_cast<double>(eps.size());
}

int solved(const std::vector<nlohmann::json>& eps) {
  int n = 0;
  for (const auto& e : eps) n += e.at("csr").get<double>() == 1.0;
  return n;
}

TEST(CommittedModel, TinyCheckpointBeatsAnUntrainedNetwork) {
  const auto dir = mapfw::test::fresh_temp_dir("committed-model");
  const std::string model = std::string(MAPFW_SOURCE_DIR) + "/models/tiny/model.mfw";
  const std::string eval = "eval --family random --count 4 --seed 0 --agents 8 --max-steps 128 --threads 1 "
                           "--solver mapfw-fast --out ";

  const auto trained = mapfw::test::run_mapfw(eval + (dir / "trained.jsonl").string() + " --model " + model);
  ASSERT_EQ(trained.code, 0) << trained.out;
  const auto init = mapfw::test::run_mapfw("model init --config tiny --seed 0 -o " + (dir / "init.mfw").string());
  ASSERT_EQ(init.code, 0) << init.out;
  const auto untrained =
      mapfw::test::run_mapfw(eval + (dir / "untrained.jsonl").string() + " --model " + (dir / "init.mfw").string());
  ASSERT_EQ(untrained.code, 0) << untrained.out;

  std::ifstream first((dir / "trained.jsonl").string());
  std::string line;
  ASSERT_TRUE(std::getline(first, line));
  EXPECT_EQ(nlohmann::json::parse(line).at("model_hash"),
            "ae09419f1bd6cdd4d38b8acbc668e7d0868198a46317f9a9659bd269ec6fa3ef")
      << "models/tiny/README.md names the model by this content SHA-256";

  const double trained_isr = mean_isr((dir / "trained.jsonl").string());
  const double untrained_isr = mean_isr((dir / "untrained.jsonl").string());
  EXPECT_GE(trained_isr, 0.5);
  EXPECT_LT(untrained_isr, 0.25);
}

// The checkpoint to evaluate (models/tiny-long-wait) through the real binary: its hash is the one
// its README names, and with sampling it solves 16-agent random instances that models/tiny does
// not. Measured: all 4 of the first four 16-map cells against models/tiny's 1 of 4 (the README's
// 16-map table), so the thresholds leave room for a changed draw or two; a broken weight file,
// loader or engine does not.
TEST(CommittedModel, TinyLongWaitSolvesWhatModelsTinyDoesNotWithSampling) {
  const auto dir = mapfw::test::fresh_temp_dir("committed-model-long");
  const std::string models = std::string(MAPFW_SOURCE_DIR) + "/models/";
  const std::string eval = "eval --family random --count 4 --seed 0 --agents 16 --max-steps 128 --threads 1 "
                           "--solver mapfw-fast+sample --out ";
  const auto checkpoint =
      mapfw::test::run_mapfw(eval + (dir / "long.jsonl").string() + " --model " + models + "tiny-long-wait/model.mfw");
  ASSERT_EQ(checkpoint.code, 0) << checkpoint.out;
  const auto tiny = mapfw::test::run_mapfw(eval + (dir / "tiny.jsonl").string() + " --model " + models + "tiny/model.mfw");
  ASSERT_EQ(tiny.code, 0) << tiny.out;

  const auto long_eps = episodes((dir / "long.jsonl").string());
  const auto tiny_eps = episodes((dir / "tiny.jsonl").string());
  ASSERT_EQ(long_eps.size(), 4u);
  ASSERT_EQ(tiny_eps.size(), 4u);
  EXPECT_EQ(long_eps[0].at("model_hash"), "2f8cc3f42e1b6054f9948f3ea41cff0267262a34b52aaa2dd2522c8f16ff0647")
      << "models/tiny-long-wait/README.md names the model by this content SHA-256";
  const int long_solved = solved(long_eps), tiny_solved = solved(tiny_eps);
  EXPECT_GE(long_solved, 3);
  EXPECT_LE(tiny_solved, 2);
}

// A sampled or shielded episode is the same whether its cell is evaluated alone or inside a
// larger suite, where the engine runs it in passes shared with other episodes and every
// episode keeps its own random stream: a published table's cell can be reproduced by running
// that cell alone. (Agent counts that are not multiples of 8 moved the old 8-observation tile
// boundaries; model_engine_test pins the engine's part bit for bit.)
TEST(CommittedModel, SampledAndShieldedEpisodesDoNotDependOnTheSuiteAroundThem) {
  const auto dir = mapfw::test::fresh_temp_dir("committed-model-suite");
  const std::string model = std::string(MAPFW_SOURCE_DIR) + "/models/tiny/model.mfw";
  const std::string eval = "eval --family random --count 4 --seed 0 --max-steps 128 --threads 1 "
                           "--solver mapfw-fast+sample,mapfw-fast+shield --model " + model;
  const auto alone = mapfw::test::run_mapfw(eval + " --agents 11 --out " + (dir / "alone.jsonl").string());
  ASSERT_EQ(alone.code, 0) << alone.out;
  const auto among = mapfw::test::run_mapfw(eval + " --agents 5,11,14 --out " + (dir / "among.jsonl").string());
  ASSERT_EQ(among.code, 0) << among.out;
  const auto a = outcomes((dir / "alone.jsonl").string()), b = outcomes((dir / "among.jsonl").string());
  ASSERT_EQ(a.size(), 8u);
  ASSERT_EQ(b.size(), 24u);
  for (const auto& [key, outcome] : a) {
    ASSERT_TRUE(b.count(key)) << key;
    EXPECT_EQ(b.at(key), outcome) << key;
  }
}

}  // namespace
