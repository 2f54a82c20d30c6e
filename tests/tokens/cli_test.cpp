// `mapfw tokens` and `mapfw dataset` run as a user would: real processes, real
// files. The tokens command is checked against the library encoder, the
// dataset commands against each other and (for the .npy export) against NumPy.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/core/simulator.hpp"
#include "mapfw/tokens/encoder.hpp"

using namespace mapfw;
namespace fs = std::filesystem;

namespace {

using test::CommandResult;
using test::run_mapfw_split;  // stdout and stderr apart: the tests parse stdout

const std::string kRandomMaps = std::string(MAPFW_SHARED_DIR) + "/data/maps/random/maps.yaml";

}  // namespace

TEST(TokensCli, JsonMatchesTheLibraryEncoder) {
  const fs::path dir = test::fresh_temp_dir("mapfw-tokens-json");
  {
    std::ofstream acts(dir / "actions.txt");
    acts << "1234012340123401\n4321043210432104\n0000111122223333\n";
  }
  const CommandResult r = run_mapfw_split("tokens --map " + kRandomMaps + " --agents 16 --seed 1 --agent 3 --step 3 --actions " +
                             (dir / "actions.txt").string() + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["tokens"].size(), 256u);

  // The same replay through the library.
  const MapSpec map = load_maps(kRandomMaps).front();
  Simulator sim(map.grid, make_instance(map, 16, 1), SimConfig{OnTarget::Nothing, 3});
  tokens::ObservationEncoder enc(map.grid);
  enc.reset(sim);
  for (const char* line : {"1234012340123401", "4321043210432104", "0000111122223333"}) {
    std::vector<Action> a;
    for (const char* c = line; *c; ++c) a.push_back(static_cast<Action>(*c - '0'));
    sim.step(a);
    enc.step(sim);
  }
  tokens::Observation expect;
  std::array<int, tokens::kMaxAgents> slots;
  enc.encode(3, expect, slots);
  EXPECT_EQ(j["tokens"].get<std::vector<int>>(), std::vector<int>(expect.begin(), expect.end()));
  std::vector<int> shown;
  for (int s : slots)
    if (s >= 0) shown.push_back(s);
  EXPECT_EQ(j["agents"].get<std::vector<int>>(), shown);
  EXPECT_EQ(shown.front(), 3);

  // The text view and clear errors.
  const CommandResult text = run_mapfw_split("tokens --map " + kRandomMaps + " --agents 16 --seed 1 --agent 3");
  EXPECT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("cost-to-go"), std::string::npos);
  EXPECT_NE(text.out.find("A: pos (0,0)"), std::string::npos) << text.out;
  const CommandResult bad = run_mapfw_split("tokens --map " + kRandomMaps + " --agents 16 --agent 40");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("--agent"), std::string::npos) << bad.err;
}

TEST(TokensCli, ReplaysAPlanFile) {
  const fs::path dir = test::fresh_temp_dir("mapfw-tokens-plan");
  const CommandResult solve = run_mapfw_split("solve --map " + kRandomMaps + " --agents 16 --seed 1 --first-only --out " +
                                 (dir / "plan.txt").string() + " --json");
  ASSERT_EQ(solve.code, 0) << solve.err;
  const int makespan = nlohmann::json::parse(solve.out)["makespan"];
  // At the end of the plan every agent stands on its goal: goal offset (0,0), greedy bits 0000.
  for (int agent : {0, 7, 15}) {
    const CommandResult r = run_mapfw_split("tokens --map " + kRandomMaps + " --agents 16 --seed 1 --plan " + (dir / "plan.txt").string() +
                               " --step " + std::to_string(makespan) + " --agent " + std::to_string(agent) + " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto t = nlohmann::json::parse(r.out)["tokens"].get<std::vector<int>>();
    EXPECT_EQ(t[tokens::block_pos(0, tokens::kOffGoalRow)], tokens::kTokValueZero) << agent;
    EXPECT_EQ(t[tokens::block_pos(0, tokens::kOffGoalCol)], tokens::kTokValueZero) << agent;
    EXPECT_EQ(t[tokens::block_pos(0, tokens::kOffGreedy)], tokens::kTokGreedyBase) << agent;
  }
  const CommandResult beyond = run_mapfw_split("tokens --map " + kRandomMaps + " --agents 16 --seed 1 --plan " +
                                  (dir / "plan.txt").string() + " --step " + std::to_string(makespan + 1));
  EXPECT_NE(beyond.code, 0);
  EXPECT_NE(beyond.err.find("beyond"), std::string::npos) << beyond.err;
  fs::remove_all(dir);
}

TEST(DatasetCli, GenerateInspectExportAndResume) {
  const fs::path dir = test::fresh_temp_dir("mapfw-tokens-dataset");
  const std::string gen = "dataset gen --families random,mazes --count 2 --seeds 0 --agents 8,16 --time-limit-ms 60000 "
                          "--expert-iterations 200 --instances-per-shard 3 --out ";
  const CommandResult a = run_mapfw_split(gen + (dir / "a").string() + " --threads 2");
  ASSERT_EQ(a.code, 0) << a.err;
  const auto ja = nlohmann::json::parse(a.out);
  EXPECT_EQ(ja["instances"], 8);
  EXPECT_EQ(ja["solved"], 8);
  EXPECT_GT(ja["rows"].get<long>(), 0);
  EXPECT_NE(a.err.find("rows/s"), std::string::npos) << a.err;  // progress with a rate

  // Same inputs, other thread count: identical shard bytes.
  const CommandResult b = run_mapfw_split(gen + (dir / "b").string() + " --threads 1");
  ASSERT_EQ(b.code, 0) << b.err;
  for (const char* f : {"shard-00000.mapfw", "shard-00001.mapfw", "shard-00002.mapfw"})
    EXPECT_EQ(test::read_file_bytes(dir / "a" / f), test::read_file_bytes(dir / "b" / f)) << f;

  // Resume: nothing left to do.
  const CommandResult again = run_mapfw_split(gen + (dir / "a").string() + " --threads 2");
  ASSERT_EQ(again.code, 0) << again.err;
  const auto jr = nlohmann::json::parse(again.out);
  EXPECT_EQ(jr["shards_skipped"], 3);
  EXPECT_EQ(jr["rows"], ja["rows"]);
  EXPECT_EQ(jr["rows_generated"], 0);

  // Inspect: counts add up.
  long rows = 0;
  for (const char* f : {"shard-00000.mapfw", "shard-00001.mapfw", "shard-00002.mapfw"}) {
    const CommandResult ins = run_mapfw_split("dataset inspect --json " + (dir / "a" / f).string());
    ASSERT_EQ(ins.code, 0) << ins.err;
    const auto ji = nlohmann::json::parse(ins.out);
    long hist = 0;
    for (long h : ji["actions"].get<std::vector<long>>()) hist += h;
    EXPECT_EQ(hist, ji["rows"].get<long>());
    rows += ji["rows"].get<long>();
  }
  EXPECT_EQ(rows, ja["rows"].get<long>());
  const CommandResult text = run_mapfw_split("dataset inspect --rows 1 " + (dir / "a" / "shard-00000.mapfw").string());
  EXPECT_EQ(text.code, 0);
  EXPECT_NE(text.out.find("CRC verified"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("row 0: episode 0"), std::string::npos) << text.out;

  // Export, then NumPy reads it back (python3-numpy is in scripts/setup.sh).
  const CommandResult ex = run_mapfw_split("dataset export --format npy --out " + (dir / "npy").string() + " " + (dir / "a").string());
  ASSERT_EQ(ex.code, 0) << ex.err;
  const std::string check =
      "/usr/bin/python3 -c \"import numpy as np; d='" + (dir / "npy").string() +
      "/'; o=np.load(d+'obs.npy'); n=np.load(d+'next_obs.npy'); a=np.load(d+'action.npy'); "
      "assert o.shape==(" + std::to_string(rows) + ",256) and o.dtype==np.uint8 and a.shape==(" + std::to_string(rows) +
      ",); assert ((n[:,129].astype(int)-45)==a).all(); print('numpy ok')\"";
  const CommandResult numpy = test::run_shell(check);
  EXPECT_EQ(numpy.code, 0) << numpy.out;
  EXPECT_EQ(numpy.out, "numpy ok\n");
  // map_hash is 16 hex digits here as in every other output (it was written in decimal).
  const auto episodes = nlohmann::json::parse(test::read_file_bytes(dir / "npy" / "episodes.json"));
  ASSERT_FALSE(episodes.empty());
  for (const auto& e : episodes) {
    const std::string hash = e.at("map_hash");
    EXPECT_EQ(hash.size(), 16u) << hash;
    EXPECT_EQ(hash.find_first_not_of("0123456789abcdef"), std::string::npos) << hash;
  }
  EXPECT_NE(text.out.find("map hash " + episodes[0].at("map_hash").get<std::string>()), std::string::npos) << text.out;

  // A damaged shard is refused with its name.
  const fs::path victim = dir / "a" / "shard-00001.mapfw";
  std::string bytes = test::read_file_bytes(victim);
  bytes[bytes.size() / 2] ^= 0x21;
  std::ofstream(victim, std::ios::binary | std::ios::trunc) << bytes;
  const CommandResult corrupt = run_mapfw_split("dataset inspect " + victim.string());
  EXPECT_NE(corrupt.code, 0);
  EXPECT_NE(corrupt.err.find("shard-00001.mapfw"), std::string::npos) << corrupt.err;
  fs::remove_all(dir);
}

// A folder's shards are skipped by name on a resume, so a run with other parameters must be
// refused (before, it "resumed": skipped every shard, wrote nothing and exited 0).
TEST(DatasetCli, ResumeWithOtherParametersIsRefusedNamingThem) {
  const fs::path dir = test::fresh_temp_dir("mapfw-tokens-manifest");
  const std::string out = (dir / "d").string();
  const std::string base = "dataset gen --families random --count 1 --time-limit-ms 60000 --expert-iterations 100 "
                           "--instances-per-shard 4 --out " + out;
  const CommandResult first = run_mapfw_split(base + " --agents 4,8 --seeds 0");
  ASSERT_EQ(first.code, 0) << first.err;
  const auto manifest = nlohmann::json::parse(test::read_file_bytes(dir / "d" / "manifest.json"));
  EXPECT_EQ(manifest["parameters"]["--agents"], "4,8");

  const CommandResult other = run_mapfw_split(base + " --agents 4,16 --seeds 0-1");
  EXPECT_EQ(other.code, 2) << other.err;
  EXPECT_NE(other.err.find("--agents: 4,8 in the folder, 4,16 now"), std::string::npos) << other.err;
  EXPECT_NE(other.err.find("--seeds: 0 in the folder, 0,1 now"), std::string::npos) << other.err;
  EXPECT_EQ(other.out, "");  // no summary: nothing ran

  // The same parameters resume (threads do not change the shards), also in older spellings:
  // --maps K for --count K, --expert-ms for --time-limit-ms, --steps for --max-steps.
  const CommandResult same = run_mapfw_split(
      "dataset gen --families random --maps 1 --expert-ms 60000 --expert-iterations 100 --instances-per-shard 4 --steps 128 "
      "--agents 4,8 --seeds 0 --threads 2 --out " + out);
  ASSERT_EQ(same.code, 0) << same.err;
  EXPECT_EQ(nlohmann::json::parse(same.out)["shards_skipped"], 1);

  // Shards without a manifest (an older mapfw's folder) cannot be told apart: refused.
  fs::remove(dir / "d" / "manifest.json");
  const CommandResult unknown = run_mapfw_split(base + " --agents 4,8 --seeds 0");
  EXPECT_EQ(unknown.code, 2) << unknown.err;
  EXPECT_NE(unknown.err.find("no manifest.json"), std::string::npos) << unknown.err;

  // --seeds is a list as in eval; the count older mapfw read there is refused, never reread as a seed.
  const CommandResult count =
      run_mapfw_split("dataset gen --families random --count 1 --agents 4 --seeds 3 --out " + (dir / "e").string());
  EXPECT_EQ(count.code, 2) << count.err;
  EXPECT_NE(count.err.find("write --seeds 0-2"), std::string::npos) << count.err;
  fs::remove_all(dir);
}
