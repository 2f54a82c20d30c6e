#pragma once
// Expert data generation (library mapfw_expert_data: tokens + solvers), SPEC §6:
// LaCAM* plans, validated and replayed in the simulator to CSR = 1 within the
// horizon, turned into rows (o_t, o_{t+1}, a_t) for every agent and step
// (waits at the goal kept), written to shard files or streamed to a trainer.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "mapfw/core/map_spec.hpp"
#include "mapfw/core/plan.hpp"
#include "mapfw/core/rng.hpp"
#include "mapfw/core/simulator.hpp"
#include "mapfw/tokens/encoder.hpp"
#include "mapfw/tokens/shard.hpp"

namespace mapfw::tokens {

struct ExpertOptions {
  double time_ms = 1000.0;   // LaCAM* budget per instance
  long max_iterations = 0;   // > 0: also stop after this many iterations (reproducible runs)
};

struct EpisodeRows {
  std::string status;  // "solved", or why the instance gave no rows
  bool ok() const { return status == "solved"; }
  ShardEpisode episode;
  ShardRows rows;      // episode index 0
  double expert_ms = 0;
};

// Rows of the first `steps` steps of `plan` (plan[0] = the simulator's current
// positions) from wherever the simulator stands, the encoder (at the same step)
// carried along: one row per agent and step, agent-minor, with the given
// episode index and the simulator's step t. Both advance with the plan. Returns
// "" or why the replay stopped (a move the simulator reverted); the rows of the
// steps before stay in `out`. Used from t = 0 (expert episodes) and from states
// a model reached (on-policy rows, ddg.hpp).
std::string append_plan_rows(Simulator& sim, ObservationEncoder& enc, const Solution& plan, int steps,
                             uint32_t episode, ShardRows& out);
// Rows of any plan: validated, replayed step by step in the simulator (every
// move must execute, CSR = 1 within `horizon`), encoded with the observation
// encoder. status says why a plan was rejected. The encoder reads `distances` (a cache of
// `grid`; by default one of its own).
EpisodeRows rows_from_plan(const Grid& grid, const Instance& inst, const Solution& sol, int horizon,
                           ShardEpisode meta, std::shared_ptr<DistanceCache> distances = nullptr);
// The instance of (map, agents, seed) solved by LaCAM* (seeded by `seed`), then rows_from_plan. The
// solver and the encoder read one cache of the map, from `distances`: the episodes on one map
// that run at the same time (threads of generate_expert_shards, of the row stream) share it.
EpisodeRows expert_episode(const MapSpec& map, int agents, uint64_t seed, int horizon, const ExpertOptions& expert,
                           DistanceCaches& distances);

// "map-name/a16/s3": the instance id recorded in shards.
std::string instance_id(const std::string& map_name, int agents, uint64_t seed);

struct ExpertTask {
  int map = 0;  // index into the map list
  int agents = 0;
  uint64_t seed = 0;
};
// Every (map, agent count, seed), map-major, in a fixed order: core's EpisodeGrid with one
// solver, the numbering of a datagen job's episodes.
std::vector<ExpertTask> plan_tasks(size_t maps, const std::vector<int>& agents, const std::vector<uint64_t>& seeds);

// Where generated expert episodes go (generate_into): add() gets every solved episode in task
// order (its rows' episode index 0), close() follows the last.
class ExpertSink {
 public:
  virtual ~ExpertSink() = default;
  virtual void add(const EpisodeRows& episode) = 0;
  virtual void close() = 0;
};

// A shard as the sink, a file or bytes in memory (ShardWriter's two forms; a worker can send the
// bytes without a scratch file): each episode gets the shard's next episode index.
class ShardSink final : public ExpertSink {
 public:
  explicit ShardSink(ShardWriter& writer) : writer_(writer) {}
  void add(const EpisodeRows& episode) override;
  void close() override { writer_.close(); }

 private:
  ShardWriter& writer_;
};

// The expert episodes of `tasks` (expert_episode, one after the other) into `sink`, closed after
// the last; `done`, when given, is called after each task with its episode, solved or not.
void generate_into(const std::vector<MapSpec>& maps, std::span<const ExpertTask> tasks, int horizon,
                   const ExpertOptions& expert, DistanceCaches& distances, ExpertSink& sink,
                   const std::function<void(const EpisodeRows&)>& done = {});

struct GenerateProgress {
  size_t instances_done = 0, instances_total = 0, solved = 0;
  uint64_t rows = 0;
  double wall_s = 0;
};

struct GenerateOptions {
  std::string out_dir;
  int threads = 1;
  int instances_per_shard = 64;  // one shard file per consecutive group of tasks
  int horizon = 128;
  ExpertOptions expert;
  uint32_t block_rows = kDefaultBlockRows;
  std::function<void(const GenerateProgress&)> progress;  // called from worker threads, serialised
};

struct GenerateSummary {
  uint64_t rows = 0;
  size_t instances = 0, solved = 0;
  size_t shards = 0, shards_skipped = 0;  // skipped: already complete from an earlier run
  double wall_s = 0, cpu_s = 0;           // cpu_s: process CPU time of this run
  double rows_per_core_s() const { return cpu_s > 0 ? rows_generated / cpu_s : 0.0; }
  uint64_t rows_generated = 0;            // rows produced by this run (not the skipped shards')
  std::vector<std::string> shard_paths;
};

// The shard file of group g: DIR/shard-00042.mapfw.
std::string shard_path(const std::string& out_dir, size_t group);
// Generates every task into shard files, `threads` groups at a time. A group
// whose shard already exists and opens cleanly is skipped (resumable).
// Deterministic for fixed inputs when expert.max_iterations bounds the search.
GenerateSummary generate_expert_shards(const std::vector<MapSpec>& maps, const std::vector<ExpertTask>& tasks,
                                 const GenerateOptions& options);

// ---- streaming ---------------------------------------------------------------

struct StreamOptions {
  std::vector<std::string> families = {"random", "mazes"};
  std::vector<int> agents = {16, 24, 32};
  int horizon = 128;
  ExpertOptions expert;
  uint64_t seed = 0;            // decides maps, instances and the row shuffle
  int threads = 1;
  size_t max_pending_episodes = 64;  // bound on episodes produced but not yet consumed
  size_t shuffle_rows = 0;      // > 0: draw rows at random from a pool of this many
  uint64_t max_instances = 0;   // 0: endless
};

// Rows produced by worker threads from freshly generated instances
// (instance k: family k % F, map seed and instance seed derived from seed and k,
// agents cycling through the list). Episodes are consumed in instance order, so
// the stream is deterministic for a fixed seed whenever the expert is
// (expert.max_iterations), whatever the thread count.
class RowStream {
 public:
  explicit RowStream(StreamOptions options);
  ~RowStream();  // stops and joins the workers
  RowStream(const RowStream&) = delete;
  RowStream& operator=(const RowStream&) = delete;

  // Appends up to n rows to `out` (episode column = instance index, wrapped to 32 bits).
  // Returns the number appended: fewer than n only when max_instances is exhausted.
  size_t next(size_t n, ShardRows& out);
  uint64_t instances_consumed() const { return next_instance_; }
  uint64_t instances_unsolved() const { return unsolved_; }

 private:
  void work();
  bool refill();  // pulls the next episode into the pool; false when exhausted

  StreamOptions options_;
  DistanceCaches distances_;  // the workers' episodes on one map share its tables
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable produced_, consumed_;
  std::map<uint64_t, std::shared_ptr<EpisodeRows>> ready_;
  uint64_t next_task_ = 0, next_instance_ = 0, unsolved_ = 0;
  bool stop_ = false;
  ShardRows pool_;
  size_t pool_pos_ = 0;
  Rng rng_;
};

}  // namespace mapfw::tokens
