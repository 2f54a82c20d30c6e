// On-policy rows (tokens/ddg.hpp) with the committed models/tiny: rows are the
// expert plan's actions from states the model reached, tokenized as the plain
// expert rows; deduplication, caps, determinism; a policy that plays the expert's
// own plan finds no divergence; bad inputs are refused clearly.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <memory>
#include <set>

#include "test_files.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/generators.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/model/engine.hpp"
#include "mapfw/model/policies.hpp"
#include "mapfw/solvers/solvers.hpp"
#include "mapfw/tokens/ddg.hpp"
#include "mapfw/tokens/decoder.hpp"
#include "mapfw/tokens/world_targets.hpp"

using namespace mapfw;
using namespace mapfw::tokens;
namespace fs = std::filesystem;

namespace {

const std::string kTiny = std::string(MAPFW_SOURCE_DIR) + "/models/tiny/model.mfw";

std::shared_ptr<model::Engine> tiny() {
  static auto engine = model::load_engine(kTiny, model::EngineOptions{1});
  return engine;
}

std::unique_ptr<model::ModelPolicy> tiny_fast() { return model::make_model_batch_policy("mapfw-fast", tiny()); }

// Reproducible expert: iteration caps end every search, the clock never does.
DdgOptions fixed_options(const std::string& out = "") {
  DdgOptions o;
  o.horizon = 64;
  o.probe_every = 8;
  o.probe_ms = 60000;
  o.label_ms = 120000;
  o.instance_expert_ms = 1e9;
  o.expert_iterations = 200;
  o.label_steps = 16;
  o.batch = 4;
  o.out_dir = out;
  return o;
}

// Plays a LaCAM* plan of each episode, computed at reset: the expert's own policy.
class ExpertPlanPolicy final : public BatchPolicy {
 public:
  void reset(std::span<const Simulator* const> sims, std::span<const uint64_t> seeds) override {
    plans_.clear();
    for (size_t i = 0; i < sims.size(); ++i) {
      solvers::SolveOptions o;
      o.time_limit_ms = 60000;
      o.max_iterations = 200;
      o.seed = seeds[i];
      const solvers::SolveResult r = solvers::solve_lacam(sims[i]->grid(), sims[i]->instance(), o);
      ASSERT_TRUE(r.solved()) << r.status;
      plans_.push_back(r.solution);
    }
  }
  void act(std::span<const Simulator* const> sims, std::span<const int> slots,
           std::span<std::vector<Action>> actions) override {
    for (size_t k = 0; k < slots.size(); ++k) {
      const Simulator& sim = *sims[slots[k]];
      const Solution& plan = plans_[slots[k]];
      const size_t t = std::min(static_cast<size_t>(sim.t()), plan.size() - 1);
      const size_t u = std::min(t + 1, plan.size() - 1);
      actions[k].resize(sim.num_agents());
      for (int i = 0; i < sim.num_agents(); ++i)
        actions[k][i] = static_cast<Action>(sim.grid().action_between(plan[t][i], plan[u][i]));
    }
  }

 private:
  std::vector<Solution> plans_;
};

struct OneInstance {
  MapSpec map;
  Instance inst;
  Rollout rollout;
  DdgInstanceResult result;
};

OneInstance label_one(const MapSpec& map, int agents, uint64_t seed, BatchPolicy& policy, const DdgOptions& o) {
  OneInstance x{map, make_instance(map, agents, seed), {}, {}};
  x.rollout = rollout_episodes({&x.map.grid}, {x.inst}, {seed}, policy, o).front();
  x.result = label_instance(x.rollout.states, x.rollout.solved, seed, o);
  return x;
}

}  // namespace

TEST(DdgFilter, DeduplicatesByObservationAndAction) {
  RowFilter f(0);
  Observation a{}, b{};
  b[7] = 3;
  EXPECT_EQ(f.offer(a, 1), RowFilter::Verdict::Kept);
  EXPECT_EQ(f.offer(a, 1), RowFilter::Verdict::Duplicate);
  EXPECT_EQ(f.offer(a, 2), RowFilter::Verdict::Kept);  // same observation, other action
  EXPECT_EQ(f.offer(b, 1), RowFilter::Verdict::Kept);
  EXPECT_EQ(f.kept_per_action(), (std::array<uint64_t, 5>{0, 2, 1, 0, 0}));
}

TEST(DdgFilter, CapsEachActionClass) {
  RowFilter f(2);
  Observation o{};
  for (int k = 0; k < 5; ++k) {
    o[0] = static_cast<uint8_t>(k);
    EXPECT_EQ(f.offer(o, 0), k < 2 ? RowFilter::Verdict::Kept : RowFilter::Verdict::Capped) << k;
  }
  EXPECT_EQ(f.offer(o, 4), RowFilter::Verdict::Kept);  // other classes are not affected
  EXPECT_EQ(f.kept_per_action(), (std::array<uint64_t, 5>{2, 0, 0, 0, 1}));
  EXPECT_THROW(f.offer(std::span<const uint8_t>(o).first(10), 0), std::invalid_argument);
}

TEST(DdgDivergence, LargestJumpsOfTheProjectedMakespan) {
  // Projected makespan t + M: 20, 26, 62, (unknown), 70 -> jumps 6 (probe 0), 36 (probe 1), 8 (probe 2, to probe 4).
  const std::vector<int> t{0, 8, 16, 24, 32}, m{20, 18, 46, -1, 38};
  auto d = find_divergences(t, m, true, 3, 1);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].probe, 1);
  EXPECT_EQ(d[0].jump, 36);
  d = find_divergences(t, m, true, 3, 5);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[1].probe, 2);
  EXPECT_EQ(d[1].jump, 8);
  EXPECT_EQ(d[2].probe, 0);
  EXPECT_TRUE(find_divergences(t, m, true, 40, 5).empty());
  // Starts at least 16 steps apart: probe 2 (t = 16) is 8 from probe 1 and passed over, probe 0 is 8 away too.
  d = find_divergences(t, m, true, 3, 5, 16);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].probe, 1);
  d = find_divergences(t, m, true, 3, 5, 8);
  EXPECT_EQ(d.size(), 3u);
  // A failed episode's worst segment is labelled even below the threshold.
  d = find_divergences(t, m, false, 40, 5);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].probe, 1);
  EXPECT_TRUE(find_divergences(t, m, false, 40, 0).empty());
  // A steady plan has no jump.
  EXPECT_TRUE(find_divergences({0, 8, 16}, {20, 12, 4}, true, 3, 5).empty());
}

TEST(Ddg, RowsAreTheExpertPlanFromTheStatesTheModelReached) {
  const MapSpec map = generate_random_map({}, 3);
  auto policy = tiny_fast();
  const DdgOptions o = fixed_options();
  const OneInstance x = label_one(map, 16, 1, *policy, o);
  const DdgInstanceResult& r = x.result;
  ASSERT_FALSE(r.divergence_t.empty()) << "tiny fails 16 agents on this map; a divergence is expected";
  ASSERT_EQ(r.plans.size(), r.divergence_t.size());
  EXPECT_EQ(r.divergence_t.size(), 1u);  // the default: the largest jump only
  EXPECT_GE(r.divergences_found, 1);
  ASSERT_GT(r.rows.size(), 0u);
  size_t checked_first = 0;
  for (size_t row = 0; row < r.rows.size(); ++row) {
    const int t = r.rows.step[row], i = r.rows.agent[row];
    // The label this row belongs to: the latest divergence at or before t.
    int j = -1;
    for (size_t k = 0; k < r.divergence_t.size(); ++k)
      if (r.divergence_t[k] <= t && t < r.divergence_t[k] + o.label_steps && (j < 0 || r.divergence_t[k] > r.divergence_t[j]))
        j = static_cast<int>(k);
    ASSERT_GE(j, 0) << "row " << row << " at t = " << t << " belongs to no label";
    const Solution& plan = r.plans[j];
    const size_t k = static_cast<size_t>(t - r.divergence_t[j]);
    ASSERT_LT(k + 1, plan.size());
    EXPECT_EQ(r.rows.action[row], map.grid.action_between(plan[k][i], plan[k + 1][i])) << "row " << row;
    // The tokens decode and re-encode to themselves; o_{t+1}'s newest own history token is a_t.
    const DecodedObservation d = decode(r.rows.obs_row(row));
    Observation o_t{}, o_next{};
    std::copy_n(r.rows.obs_row(row).begin(), kSeqLen, o_t.begin());
    std::copy_n(r.rows.next_row(row).begin(), kSeqLen, o_next.begin());
    EXPECT_EQ(encode_tokens(d), o_t) << "row " << row;
    EXPECT_EQ(world_targets(o_t, o_next).target_logit[kOwnLastActionPos], action_token(r.rows.action[row]));
    if (k == 0) {
      // At the divergence state: exactly the plain encoder's observation of the model's
      // trajectory (its executed moves in the history), and the plan starts there.
      for (const RolloutState& s : x.rollout.states)
        if (s.sim.t() == t) {
          Observation want{};
          s.encoder.encode(i, want);
          EXPECT_EQ(want, o_t) << "row " << row;
          EXPECT_EQ(plan[0][i], s.sim.positions()[i]);
          if (t > 0) {
            EXPECT_EQ(d.agents[0].history.back(), static_cast<int>(s.sim.executed()[i]));
          }
          ++checked_first;
        }
    }
  }
  EXPECT_EQ(checked_first, r.divergence_t.size() * 16u);
}

TEST(Ddg, ThePolicyOfTheExpertDivergesNowhere) {
  ExpertPlanPolicy expert;
  const DdgOptions o = fixed_options();
  for (const MapSpec& map : {generate_random_map({}, 3), generate_maze({}, 4)}) {
    const OneInstance x = label_one(map, 16, 1, expert, o);
    EXPECT_TRUE(x.result.model_solved) << map.name;
    EXPECT_TRUE(x.result.divergence_t.empty()) << map.name << ": jump " << x.result.jumps.front();
    EXPECT_EQ(x.result.rows.size(), 0u);
  }
}

TEST(Ddg, AnInstanceTheModelSolvesGivesFewRows) {
  // Tiny solves 4 agents on an empty 8x8 room; a jump above 3 there would be a probe's noise.
  const MapSpec room = generate_empty(8, 8);
  auto policy = tiny_fast();
  const OneInstance x = label_one(room, 4, 0, *policy, fixed_options());
  ASSERT_TRUE(x.result.model_solved);
  EXPECT_LE(x.result.divergence_t.size(), 1u);
  EXPECT_LE(x.result.rows.size(), 4u * 16u);
}

TEST(Ddg, ShardsAreDeterministicDeduplicatedAndCapped) {
  const std::vector<MapSpec> maps = {generate_random_map({}, 5), generate_maze({}, 6)};
  const auto tasks = plan_tasks(maps.size(), {16}, {0});
  const fs::path root = test::fresh_temp_dir("ddg-shards");
  DdgSummary s[3];
  for (int run = 0; run < 3; ++run) {
    DdgOptions o = fixed_options((root / std::to_string(run)).string());
    o.horizon = 48;
    o.max_divergences = 2;
    o.threads = run == 1 ? 2 : 1;
    o.batch = run == 1 ? 1 : 2;           // batching and threads change nothing
    o.max_per_action = run == 2 ? 20 : 0;  // run 2: capped
    auto policy = tiny_fast();
    s[run] = generate_ddg(maps, tasks, *policy, o);
    ASSERT_EQ(s[run].instances, 2u);
  }
  ASSERT_GT(s[0].rows_kept, 0u);
  EXPECT_EQ(s[0].rows_kept + s[0].rows_duplicate, s[0].rows_labelled);
  EXPECT_EQ(s[0].divergences, s[1].divergences);
  EXPECT_GE(s[0].divergences_found, s[0].divergences);
  EXPECT_LE(s[0].divergences, 2u * 2u);  // at most --divergences per instance
  ASSERT_EQ(s[0].shard_paths.size(), 1u);
  EXPECT_EQ(test::read_file_bytes(s[0].shard_paths[0]), test::read_file_bytes(s[1].shard_paths[0]));

  // The shard reads back; no (observation, action) twice; the cap holds.
  for (int run : {0, 2}) {
    const ShardRows rows = ShardReader(s[run].shard_paths[0]).read_all();
    ASSERT_EQ(rows.size(), s[run].rows_kept);
    std::set<std::string> seen;
    std::array<uint64_t, 5> per_action{};
    for (size_t r = 0; r < rows.size(); ++r) {
      std::string key(rows.obs_row(r).begin(), rows.obs_row(r).end());
      key.push_back(static_cast<char>(rows.action[r]));
      EXPECT_TRUE(seen.insert(key).second) << "row " << r << " repeats an earlier one";
      ++per_action[rows.action[r]];
    }
    EXPECT_EQ(per_action, s[run].rows_per_action);
    if (run == 2)
      for (uint64_t n : per_action) {
        EXPECT_LE(n, 20u);
      }
  }
  EXPECT_GT(s[2].rows_capped, 0u);
  EXPECT_LT(s[2].rows_kept, s[0].rows_kept);
}

TEST(Ddg, BadInputsAreRefusedClearly) {
  auto policy = tiny_fast();
  const fs::path root = test::fresh_temp_dir("ddg-bad");
  // More agents than the room holds: named before any rollout.
  const std::vector<MapSpec> room = {generate_empty(3, 3)};
  try {
    generate_ddg(room, plan_tasks(1, {20}, {0}), *policy, fixed_options((root / "a").string()));
    FAIL() << "an instance that cannot be placed was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("20"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(root / "a"));
  // A folder that already holds shards.
  fs::create_directories(root / "b");
  test::write_file_bytes(root / "b" / "shard-00000.mapfw", "x");
  try {
    generate_ddg({generate_empty(8, 8)}, plan_tasks(1, {2}, {0}), *policy, fixed_options((root / "b").string()));
    FAIL() << "a folder with shards was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find((root / "b").string()), std::string::npos) << e.what();
  }
  // A weight file that is not there.
  try {
    model::load_engine((root / "missing.mfw").string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.mfw"), std::string::npos) << e.what();
  }
}
