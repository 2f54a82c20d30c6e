#pragma once
// On-policy expert rows, the "delta data generation" of MAPF-GPT-DDG
// (docs/shards.md, "On-policy rows"), in library mapfw_expert_data. A policy (the
// current model, through core's BatchPolicy interface, so that this layer needs
// no model code) is rolled out on training instances; LaCAM* probes estimate the
// makespan the expert still needs from every probe_every-th state it reached;
// where the projected makespan (t + the expert's remaining makespan) jumps
// between two probes by more than min_jump, or the episode fails, the expert's
// plan from the state at the start of that segment is replayed for label_steps
// steps and gives rows (o_t, o_{t+1}, a_t) for every agent, tokenized exactly
// as the plain expert rows are (append_plan_rows), the observation history being
// the model's own. Rows are deduplicated by (observation, action) and capped
// per action class over the whole run, and written to shard files.
#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <unordered_set>
#include <vector>

#include "mapfw/core/map_spec.hpp"
#include "mapfw/core/policy.hpp"
#include "mapfw/tokens/expert_data.hpp"
#include "mapfw/tokens/shard.hpp"

namespace mapfw::tokens {

struct DdgOptions {
  int horizon = 128;          // model rollout length (steps)
  int probe_every = 16;       // a LaCAM* probe at t = 0, P, 2P, ... and at the rollout's last state
  double probe_ms = 50;       // LaCAM* budget of one probe
  double label_ms = 300;      // LaCAM* budget of the plan the rows come from
  long expert_iterations = 0; // > 0: also cap every LaCAM* run (reproducible runs)
  int min_jump = 3;           // a segment diverges when the projected makespan grows by more
  int max_divergences = 1;    // per instance: the largest jumps first (DDG: 1)
  int label_steps = 32;       // expert steps labelled from each divergence state
  double instance_expert_ms = 10000;  // per instance: probes and labels stop once spent
  double total_expert_s = 0;          // whole run: no new instance once spent; 0 = no limit
  uint64_t max_per_action = 0;        // rows kept per action class; 0 = no cap
  int batch = 16;                     // instances rolled out together (one forward pass per step)
  int threads = 1;                    // expert threads (the policy has its own)
  int instances_per_shard = 64;
  uint32_t block_rows = kDefaultBlockRows;
  std::string out_dir;
};

// What one instance gave, before deduplication and caps.
struct DdgInstanceResult {
  bool model_solved = false;    // the rollout reached CSR = 1 within the horizon
  int model_steps = 0;
  std::vector<int> probe_t;         // probe times
  std::vector<int> probe_makespan;  // the expert's remaining makespan there; -1: the probe found no plan
  int divergences_found = 0;        // segments that diverge (find_divergences without the per-instance limit)
  std::vector<int> divergence_t;    // the labelled states, by decreasing jump
  std::vector<int> jumps;           // their jumps in projected makespan
  std::vector<Solution> plans;      // the expert's plan from each labelled state (rows: its first label_steps steps)
  double expert_ms = 0;             // LaCAM* time spent on this instance
  bool budget_stopped = false;      // the per-instance budget cut probing or labelling short
  std::string note;                 // why a label gave no rows, if one did not
  ShardRows rows;                   // episode index 0
};

struct DdgProgress {
  size_t instances_done = 0, instances_total = 0, divergences = 0;
  uint64_t rows_kept = 0;
  double wall_s = 0;
};

struct DdgSummary {
  size_t instances = 0;            // rolled out
  size_t instances_skipped = 0;    // not started: the total expert budget was spent
  size_t model_solved = 0;
  size_t divergences_found = 0;    // divergent segments, before the per-instance limit
  size_t divergences = 0;          // labelled
  uint64_t rows_labelled = 0;      // before deduplication and caps
  uint64_t rows_duplicate = 0, rows_capped = 0, rows_kept = 0;
  std::array<uint64_t, 5> rows_per_action{};  // kept
  size_t shards = 0;
  double expert_s = 0;             // LaCAM* time, summed over instances
  double rollout_s = 0;            // wall time of the rollouts (the policy's forward passes and the simulators)
  double wall_s = 0, cpu_s = 0;    // cpu_s: process CPU time of the run (rollout included)
  double rows_per_cpu_s() const { return cpu_s > 0 ? rows_kept / cpu_s : 0.0; }
  double divergences_per_instance() const { return instances ? static_cast<double>(divergences_found) / instances : 0.0; }
  std::vector<std::string> shard_paths;
};

// Keeps the first row of each (observation, action) and at most max_per_action
// rows of each action class, in the order rows are offered.
class RowFilter {
 public:
  explicit RowFilter(uint64_t max_per_action) : max_per_action_(max_per_action) {}
  enum class Verdict { Kept, Duplicate, Capped };
  Verdict offer(std::span<const uint8_t> obs, uint8_t action);
  const std::array<uint64_t, 5>& kept_per_action() const { return kept_; }

 private:
  uint64_t max_per_action_;
  std::array<uint64_t, 5> kept_{};
  std::unordered_set<std::string> seen_;  // 256 tokens + the action, whole (no hash collisions)
};

// The divergences of one rollout: probe times and the expert's remaining
// makespan there (-1 = unknown) -> indices k of segments [probe k, probe k+1]
// to label, by decreasing jump (ties: earlier first). Jumps above min_jump, at
// most max_divergences, each starting at least min_gap steps from those taken
// before it (labels of label_steps from neighbouring states would mostly repeat
// each other); a failed episode gets its largest jump even below.
struct Divergence {
  int probe = 0;
  int jump = 0;
};
std::vector<Divergence> find_divergences(const std::vector<int>& probe_t, const std::vector<int>& probe_makespan,
                                         bool model_solved, int min_jump, int max_divergences, int min_gap = 0);

// One instance from its rollout's recorded states (ddg_instance.cpp): probes,
// divergences, labels. `states` are the rollout's simulators (and encoders at
// the same step) at the probe times; `seed` seeds every LaCAM* run.
struct RolloutState {
  Simulator sim;
  ObservationEncoder encoder;
};
DdgInstanceResult label_instance(const std::vector<RolloutState>& states, bool model_solved, uint64_t seed,
                                 const DdgOptions& options);

// The policy's rollout of several instances at once (ddg_rollout.cpp): reset
// together, one act() per step for the episodes not yet done, at most horizon
// steps; the states at t = 0, P, 2P, ... and the last one are kept. The
// simulators' own limit is horizon + label_steps, so that labels started late
// in the rollout may run past its end.
struct Rollout {
  std::vector<RolloutState> states;
  bool solved = false;
  int steps = 0;
};
std::vector<Rollout> rollout_episodes(const std::vector<const Grid*>& grids, const std::vector<Instance>& instances,
                                      const std::vector<uint64_t>& seeds, BatchPolicy& policy, const DdgOptions& options);

// Rolls `policy` out on instances (maps[t.map], t.agents, t.seed) batch by
// batch, labels each, filters the rows in instance order and writes shards
// DIR/shard-NNNNN.mapfw of instances_per_shard instances each. Refuses (InputError
// naming the folder) an out_dir that already holds shards. An instance that
// cannot be placed throws std::invalid_argument before any rollout. Deterministic
// for fixed inputs when expert_iterations bounds LaCAM* and no budget cuts in.
DdgSummary generate_ddg(const std::vector<MapSpec>& maps, const std::vector<ExpertTask>& tasks, BatchPolicy& policy,
                        const DdgOptions& options, const std::function<void(const DdgProgress&)>& progress = {});

}  // namespace mapfw::tokens
