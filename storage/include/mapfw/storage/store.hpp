#pragma once
// The coordinator's state machine over SQLite. Every method is one transaction,
// so a coordinator killed at any instant restarts from a consistent file:
// a shard is PENDING, LEASED (with an expiry), COMPLETED (its rows stored in
// the same transaction that marked it), FAILED or CANCELLED. Thread-safe: every write goes
// through one connection behind a mutex (SQLite serialises writers anyway); reads go through
// read-only connections of their own (StoreOptions::read_connections), so in WAL mode they see
// the last commit without waiting for a write in progress.
//
// Times are wall-clock milliseconds since the epoch passed in by the caller,
// so leases survive a restart and tests can drive the clock.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mapfw/core/atomic_file.hpp"
#include "mapfw/core/sha256.hpp"
#include "mapfw/storage/sqlite.hpp"
#include "mapfw/v1/service.pb.h"

namespace mapfw::storage {

struct NewShard {
  int64_t first_episode = 0;
  int32_t episode_count = 0;
};

struct Lease {
  v1::ShardRef ref;
  int64_t first_episode = 0;
  int32_t episode_count = 0;
  int64_t expires_ms = 0;
};

enum class CompleteOutcome { Accepted, Duplicate, Rejected };
struct CompleteResult {
  CompleteOutcome outcome = CompleteOutcome::Rejected;
  std::string message;
};

// What a completion may carry, decided from its header before its rows arrive.
struct CompletionCheck {
  CompleteOutcome outcome = CompleteOutcome::Rejected;  // Accepted: go on reading
  std::string message;
  v1::JobKind kind = v1::JOB_KIND_UNSPECIFIED;
  int64_t first_episode = 0;
  int32_t episode_count = 0;
};

// A datagen shard file that has arrived whole and matches its hash.
struct ShardFile {
  std::string name;
  std::string data;
  std::string sha256;
};

struct ShardStateCount {
  int64_t job_id;
  std::string state;  // pending, leased, completed, failed, cancelled
  int64_t count;
};
// One group of stored episodes: sums, so that a mean over several groups weighs each
// group by its episodes (csr_sum / episodes summed alike).
struct SuccessRate {
  int64_t job_id;
  std::string family, solver, model_hash;  // model_hash: empty for solvers without a model
  int agents;
  int64_t episodes;
  double csr_sum, isr_sum;
  std::string instance_scheme;  // groups of different schemes are never averaged together
};
// Work waiting in the coordinator: jobs not finished, and their shards not finished.
struct QueueCounts {
  int64_t jobs = 0;
  int64_t shards = 0;  // pending or leased
};
// The shards a worker holds in one job, and when the oldest of those leases was handed out.
struct LeaseAge {
  int64_t job_id, worker_id, leases, oldest_started_ms;
};
struct WorkerInfo {
  int64_t id;
  std::string name;
  int threads;
  int64_t last_heartbeat_ms;
};

struct StoreOptions {
  // Read-only connections for the reads (job status and listings, results, models, counters,
  // metrics). 0: the reads share the writer's connection and wait for its mutex, as before
  // (the baseline token_holder_bench measures against). A file that is not in WAL mode gets 0.
  int read_connections = 4;
};

class ReadConnections;

// A model arriving in chunks (UploadModel), written to a temporary file in the store's models
// folder and hashed as it comes, so memory holds one chunk whatever the model's size. The caller
// bounds the size before each add(). Store::add_model names the file by its hash (fsync, rename,
// then its row); dropped without that (refused, failed or cancelled), the file is removed.
class ModelUpload {
 public:
  explicit ModelUpload(const std::string& models_dir);
  void add(std::string_view chunk);
  int64_t size() const { return static_cast<int64_t>(file_.size()); }
  const std::string& sha256();  // of everything added; add() ends with it

 private:
  friend class Store;
  AtomicFile file_;
  Sha256 hash_;
  std::string digest_;
};

// An uploaded model: its file (models/<sha256> in the store's files folder) and size.
struct StoredModel {
  std::string path;
  int64_t size = 0;
};

class Store {
 public:
  // Opens (creating) the database and migrates it; shard files go to `<path>.files/`.
  explicit Store(const std::string& path, StoreOptions options = {});
  ~Store();
  int read_connections() const;  // as opened: 0 when the reads use the writer's connection
  const std::string& path() const { return db_.path(); }
  std::string files_dir() const { return db_.path() + ".files"; }

  // Jobs. `spec` is the serialised spec with defaults applied. The shards go in in batches of
  // kShardBatch, each its own transaction under the mutex, so a job of a million shards never
  // holds the store for more than one batch (other calls, and leases of the job's first
  // shards, go on in between). A job counts as finished only once all its shards are in; a
  // coordinator stopped halfway completes the job's shards when it opens the store again.
  static constexpr size_t kShardBatch = 10000;
  int64_t create_job(const v1::JobSpec& spec, const std::string& family, int64_t episodes,
                     const std::vector<NewShard>& shards, int64_t now_ms);
  QueueCounts queued();
  std::optional<v1::JobSpec> job_spec(int64_t job_id);
  std::optional<v1::JobStatus> job_status(int64_t job_id);
  std::vector<v1::JobStatus> list_jobs(int limit);
  // Marks the job and every unfinished shard cancelled; false if the job is unknown.
  bool cancel_job(int64_t job_id, int64_t now_ms);

  // Workers.
  int64_t register_worker(const std::string& name, int threads, int64_t now_ms);
  // Re-registration after a coordinator restart keeps the id; false if unknown.
  bool touch_worker(int64_t worker_id, int64_t now_ms);
  std::vector<WorkerInfo> workers();

  // Shards. lease_next hands out the oldest pending shard of the oldest job.
  std::optional<Lease> lease_next(int64_t worker_id, int64_t now_ms, int64_t lease_ms);
  // Extends a lease the worker still holds; false if it lost it.
  bool extend_lease(const v1::ShardRef& ref, int64_t worker_id, int64_t now_ms, int64_t lease_ms);
  // Returns expired leases to the queue (counting a failure); returns how many expired.
  int expire_leases(int64_t now_ms);
  // Whether worker_id may complete this attempt: the attempt must have been leased
  // to that worker, and the shard be neither failed nor cancelled (Duplicate when it
  // is already completed). Reads only. complete_shard applies the same rules.
  CompletionCheck check_completion(const v1::ShardRef& ref, int64_t worker_id);
  // Stores the result of one attempt, once per shard: rows must cover the
  // shard's episodes exactly (eval) and a file must be present (datagen).
  CompleteResult complete_shard(const v1::ShardRef& ref, int64_t worker_id, const std::vector<v1::EpisodeRow>& rows,
                                const std::optional<ShardFile>& file, int64_t now_ms);
  // A failed attempt (give_back: requeued without counting a failure). False if the worker does not hold it.
  bool fail_shard(const v1::ShardRef& ref, int64_t worker_id, const std::string& error, bool give_back, int64_t now_ms);

  // Results.
  // Rows with episode_index > after, in episode order, at most `limit` (paged so
  // a slow reader never holds the store).
  std::vector<v1::EpisodeRow> rows_after(int64_t job_id, int64_t after, int limit);
  int64_t row_count(int64_t job_id);
  std::optional<std::string> shard_file_path(int64_t job_id, int shard_index);

  // Models by the SHA-256 of their file, each a file in models_dir().
  std::string models_dir() const { return files_dir() + "/models"; }
  bool has_model(const std::string& sha256);
  // Puts the finished upload in place under its hash (a model already there is kept as it is).
  void add_model(ModelUpload& upload, int64_t now_ms);
  std::optional<StoredModel> model_file(const std::string& sha256);
  // The whole model in memory (SubmitJob's check of a solver against its model).
  std::optional<std::string> model(const std::string& sha256);

  // Persistent counters (rejected calls, dropped duplicates) and metric queries.
  void add_counter(const std::string& name, int64_t delta);
  int64_t counter(const std::string& name);
  std::vector<ShardStateCount> shard_state_counts();
  std::vector<SuccessRate> success_rates();
  std::vector<LeaseAge> lease_ages();
  int64_t total_rows();
  int64_t row_changes();  // rows this process has written (a cost gauge for /metrics)

 private:
  void finish_job_if_done(int64_t job_id, int64_t now_ms);
  void insert_shards(int64_t job_id, const std::vector<NewShard>& shards, size_t from, size_t to);
  void complete_interrupted_jobs();
  void move_models_to_files();
  void end_attempt(const v1::ShardRef& ref, const char* outcome, const std::string& error, int64_t now_ms);
  // Reads on a given connection: a reader's, or the writer's inside its transaction.
  static std::optional<v1::JobStatus> job_status_in(Database& db, int64_t job_id);
  static CompletionCheck check_completion_in(Database& db, const v1::ShardRef& ref, int64_t worker_id);

  std::mutex mutex_;  // the writer's: held for each write transaction
  Database db_;
  std::unique_ptr<ReadConnections> readers_;
  std::mutex finished_shard_counts_mutex_;
  std::map<int64_t, std::vector<ShardStateCount>> finished_shard_counts_;  // see shard_state_counts()
};

const char* shard_state_label(int state);

}  // namespace mapfw::storage
