// The expert pipeline: rows from plans (hand plan, rejected plans), LaCAM*
// episodes, resumable and deterministic shard generation, the row stream.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "test_files.hpp"
#include "mapfw/core/generators.hpp"
#include "mapfw/solvers/solvers.hpp"
#include "mapfw/tokens/expert_data.hpp"
#include "mapfw/tokens/world_targets.hpp"

using namespace mapfw;
using namespace mapfw::tokens;
namespace fs = std::filesystem;

namespace {

// Reproducible expert: the iteration cap, not the clock, ends the search.
ExpertOptions fixed_expert() {
  ExpertOptions e;
  e.time_ms = 60000;
  e.max_iterations = 300;
  return e;
}

// Invariants every row of a solved episode satisfies.
void check_rows(const ShardRows& rows) {
  for (size_t r = 0; r < rows.size(); ++r) {
    Observation o, x;
    std::copy_n(rows.obs_row(r).begin(), kSeqLen, o.begin());
    std::copy_n(rows.next_row(r).begin(), kSeqLen, x.begin());
    const WorldTargets t = world_targets(o, x);
    // The newest history token of slot 0 in o_{t+1} is the row's own action.
    ASSERT_EQ(t.target_logit[kOwnLastActionPos], action_token(rows.action[r])) << "row " << r;
  }
}

}  // namespace

TEST(ExpertData, RowsFromAHandPlan) {
  // 1x5 corridor: agent 0 walks from col 0 to col 2 while agent 1 waits on its goal at col 4.
  const Grid g = Grid::empty(1, 5);
  const Instance inst{{0, 4}, {2, 4 - 1}};
  // Agent 1 moves left one step at t=1 to col 3.
  const Solution sol = {{0, 4}, {1, 4}, {2, 3}};
  const EpisodeRows ep = rows_from_plan(g, inst, sol, 128, ShardEpisode{"corridor/a2/s0", "corridor", g.hash(), 0});
  ASSERT_TRUE(ep.ok()) << ep.status;
  ASSERT_EQ(ep.rows.size(), 4u);  // 2 agents x 2 steps, agent-minor
  EXPECT_EQ(ep.rows.action, (std::vector<uint8_t>{kRight, kWait, kRight, kLeft}));
  EXPECT_EQ(ep.rows.agent, (std::vector<uint16_t>{0, 1, 0, 1}));
  EXPECT_EQ(ep.rows.step, (std::vector<uint16_t>{0, 0, 1, 1}));
  EXPECT_EQ(ep.episode.steps, 2u);
  EXPECT_EQ(ep.episode.agents, 2u);
  // o_{t+1} of a row is o_t of the same agent's next row.
  EXPECT_TRUE(std::equal(ep.rows.next_row(0).begin(), ep.rows.next_row(0).end(), ep.rows.obs_row(2).begin()));
  EXPECT_TRUE(std::equal(ep.rows.next_row(1).begin(), ep.rows.next_row(1).end(), ep.rows.obs_row(3).begin()));
  check_rows(ep.rows);
}

TEST(ExpertData, RejectedPlans) {
  const Grid g = Grid::empty(1, 5);
  const Instance inst{{0, 2}, {1, 3}};
  // Vertex conflict at t=1.
  EXPECT_FALSE(rows_from_plan(g, inst, {{0, 2}, {1, 1}, {1, 3}}, 128, {}).ok());
  // Longer than the horizon.
  const EpisodeRows late = rows_from_plan(g, inst, {{0, 2}, {0, 2}, {1, 3}}, 1, {});
  EXPECT_FALSE(late.ok());
  EXPECT_NE(late.status.find("horizon"), std::string::npos) << late.status;
  EXPECT_EQ(late.rows.size(), 0u);
}

TEST(ExpertData, ExpertEpisodeOnTrainingMaps) {
  DistanceCaches distances;
  for (const MapSpec& map : {generate_random_map({}, 1), generate_maze({}, 2)}) {
    const EpisodeRows ep = expert_episode(map, 16, 3, 128, fixed_expert(), distances);
    ASSERT_TRUE(ep.ok()) << map.name << ": " << ep.status;
    EXPECT_EQ(ep.rows.size(), 16u * ep.episode.steps);
    EXPECT_EQ(ep.episode.instance, instance_id(map.name, 16, 3));
    EXPECT_EQ(ep.episode.map_hash, map.grid.hash());
    EXPECT_GE(ep.episode.soc, static_cast<int64_t>(ep.episode.steps));
    check_rows(ep.rows);
  }
}

// The expert's solver and encoder read the cache that the caller's DistanceCaches holds for the map
// (what the other episodes on it get): their tables are there afterwards, one per goal.
TEST(ExpertData, ExpertEpisodeReadsTheCallersDistanceCache) {
  const MapSpec map = generate_maze({}, 2);
  DistanceCaches distances;
  const auto held = distances.of(map.grid);
  const EpisodeRows ep = expert_episode(map, 16, 3, 128, fixed_expert(), distances);
  ASSERT_TRUE(ep.ok()) << ep.status;
  EXPECT_EQ(held->tables(), 16u);
  // Each part on its own: the solver and the replay's encoder fill the cache they are given.
  const Instance inst = make_instance(map, 16, 3);
  const auto for_solver = std::make_shared<DistanceCache>(map.grid);
  const auto for_rows = std::make_shared<DistanceCache>(map.grid);
  solvers::SolveOptions first;
  first.anytime = false;
  const solvers::SolveResult plan = solvers::solve_lacam(map.grid, inst, first, for_solver);
  ASSERT_TRUE(plan.solved());
  EXPECT_EQ(for_solver->tables(), 16u);
  EXPECT_TRUE(rows_from_plan(map.grid, inst, plan.solution, 128, {}, for_rows).ok());
  EXPECT_EQ(for_rows->tables(), 16u);
}

// Generation into a sink: a shard written to memory holds the bytes generate_expert_shards writes to its
// file (a worker can send it without a scratch file), and the callback sees every task in order.
TEST(ExpertData, GenerateIntoAShardInMemoryGivesTheFilesBytes) {
  const std::vector<MapSpec> maps = {generate_random_map({}, 4), generate_maze({}, 5)};
  const auto tasks = plan_tasks(maps.size(), {4, 8}, {0});
  GenerateOptions opt;
  opt.instances_per_shard = static_cast<int>(tasks.size());
  opt.expert = fixed_expert();
  opt.block_rows = 64;
  const fs::path dir = test::fresh_temp_dir("mapfw-tokens-gen_sink");
  opt.out_dir = dir.string();
  const GenerateSummary file = generate_expert_shards(maps, tasks, opt);
  ASSERT_EQ(file.shards, 1u);
  std::string bytes = "left over";
  ShardWriter writer(&bytes, opt.block_rows);
  ShardSink sink(writer);
  DistanceCaches distances;
  std::vector<std::string> seen;
  generate_into(maps, tasks, opt.horizon, opt.expert, distances, sink,
                [&](const EpisodeRows& ep) { seen.push_back(ep.episode.instance); });
  EXPECT_EQ(bytes, test::read_file_bytes(shard_path(dir.string(), 0)));
  ASSERT_EQ(seen.size(), tasks.size());
  EXPECT_EQ(seen[1], instance_id(maps[0].name, 8, 0));
}

TEST(ExpertData, GenerationIsDeterministicAndResumable) {
  const std::vector<MapSpec> maps = {generate_random_map({}, 4), generate_maze({}, 5)};
  const auto tasks = plan_tasks(maps.size(), {4, 8}, {0, 1});
  ASSERT_EQ(tasks.size(), 8u);
  GenerateOptions opt;
  opt.threads = 2;
  opt.instances_per_shard = 3;
  opt.expert = fixed_expert();
  opt.block_rows = 64;
  const fs::path a = test::fresh_temp_dir("mapfw-tokens-gen_a"), b = test::fresh_temp_dir("mapfw-tokens-gen_b");
  opt.out_dir = a.string();
  const GenerateSummary sa = generate_expert_shards(maps, tasks, opt);
  opt.threads = 1;
  opt.out_dir = b.string();
  const GenerateSummary sb = generate_expert_shards(maps, tasks, opt);
  EXPECT_EQ(sa.shards, 3u);
  EXPECT_EQ(sa.instances, 8u);
  EXPECT_EQ(sa.solved, 8u);
  EXPECT_GT(sa.rows, 0u);
  EXPECT_EQ(sa.rows, sb.rows);
  for (size_t g = 0; g < sa.shards; ++g)
    EXPECT_EQ(test::read_file_bytes(shard_path(a.string(), g)), test::read_file_bytes(shard_path(b.string(), g))) << "shard " << g;
  // Provenance: the first shard holds tasks 0..2 in order.
  const ShardReader r0(shard_path(a.string(), 0));
  ASSERT_EQ(r0.episodes().size(), 3u);
  EXPECT_EQ(r0.episodes()[2].instance, instance_id(maps[0].name, 8, 0));
  // A re-run skips finished shards; a damaged one is regenerated identically.
  const std::string good = test::read_file_bytes(shard_path(a.string(), 1));
  {
    std::ofstream out(shard_path(a.string(), 1), std::ios::binary | std::ios::trunc);
    out << good.substr(0, good.size() / 2);
  }
  opt.out_dir = a.string();
  const GenerateSummary again = generate_expert_shards(maps, tasks, opt);
  EXPECT_EQ(again.shards_skipped, 2u);
  EXPECT_EQ(again.rows, sa.rows);
  EXPECT_EQ(test::read_file_bytes(shard_path(a.string(), 1)), good);
}

TEST(ExpertData, StreamIsDeterministicWithAnyThreadCount) {
  StreamOptions opt;
  opt.agents = {4, 8};
  opt.expert = fixed_expert();
  opt.seed = 9;
  opt.max_instances = 5;
  opt.max_pending_episodes = 2;
  auto drain = [&](int threads, size_t shuffle) {
    StreamOptions o = opt;
    o.threads = threads;
    o.shuffle_rows = shuffle;
    RowStream stream(o);
    ShardRows all;
    while (stream.next(97, all) == 97) {
    }
    EXPECT_EQ(stream.instances_consumed(), 5u);
    return all;
  };
  const ShardRows one = drain(1, 0), three = drain(3, 0);
  ASSERT_GT(one.size(), 0u);
  EXPECT_EQ(one.obs, three.obs);
  EXPECT_EQ(one.action, three.action);
  EXPECT_EQ(one.episode.front(), 0u);
  check_rows(one);
  // Shuffled: the same rows in another, seeded order.
  const ShardRows s1 = drain(2, 300), s2 = drain(1, 300);
  EXPECT_EQ(s1.obs, s2.obs);
  EXPECT_EQ(s1.size(), one.size());
  EXPECT_NE(s1.obs, one.obs);
  check_rows(s1);
}

TEST(ExpertData, StreamStopsCleanlyWhenDestroyedEarly) {
  StreamOptions opt;
  opt.agents = {8};
  opt.expert = fixed_expert();
  opt.threads = 2;
  RowStream stream(opt);  // endless
  ShardRows rows;
  EXPECT_EQ(stream.next(10, rows), 10u);
}
