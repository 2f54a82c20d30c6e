#include "mapfw/storage/store.hpp"

#include <signal.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <tuple>
#include <stdexcept>

#include "mapfw/core/atomic_file.hpp"
#include "mapfw/core/instance.hpp"
#include "job_spec_columns.hpp"
#include "mapfw/storage/migrations.hpp"
#include "read_connections.hpp"

namespace mapfw::storage {
namespace {

constexpr int kPending = v1::PENDING, kLeased = v1::LEASED, kCompleted = v1::COMPLETED, kFailed = v1::SHARD_FAILED,
              kCancelled = v1::SHARD_CANCELLED;

// The temporary name of an upload in the models folder (AtomicFile adds .tmp.PID.N): never a
// SHA-256, so never taken for a model.
constexpr std::string_view kIncomingModel = "incoming";

std::filesystem::path incoming_model(const std::string& models_dir) {
  std::filesystem::create_directories(models_dir);
  return std::filesystem::path(models_dir) / kIncomingModel;
}

// Whether an upload's temporary file (incoming.tmp.PID.N) belongs to a process that has ended.
bool left_by_an_ended_process(const std::string& name) {
  const std::string prefix = std::string(kIncomingModel) + ".tmp.";
  if (name.rfind(prefix, 0) != 0) return false;
  const std::string rest = name.substr(prefix.size());
  const auto dot = rest.find('.');
  if (dot == 0 || dot == std::string::npos || rest.find_first_not_of("0123456789") != dot) return false;
  const long pid = std::stol(rest.substr(0, dot));
  return pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

int64_t wall_now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

const char* shard_state_label(int state) {
  switch (state) {
    case kPending: return "pending";
    case kLeased: return "leased";
    case kCompleted: return "completed";
    case kFailed: return "failed";
    case kCancelled: return "cancelled";
    default: return "unknown";
  }
}

Store::Store(const std::string& path, StoreOptions options) : db_(path) {
  migrate(db_);
  backfill_job_spec_columns(db_);  // jobs stored before the views existed
  complete_interrupted_jobs();
  move_models_to_files();
  // Opened after the migrations, so the readers see the current schema. Outside WAL mode (a
  // file system without the shared memory WAL needs) a reader would wait for the writer's
  // commit anyway, so the reads stay on the writer's connection.
  const bool wal = db_.journal_mode() == "wal";
  readers_ = std::make_unique<ReadConnections>(db_, mutex_, wal ? std::max(0, options.read_connections) : 0);
}

Store::~Store() = default;

int Store::read_connections() const { return readers_->count(); }

// Shards [from, to) of a job, in the caller's transaction. A job cancelled while its shards
// were still going in gets the rest cancelled, so none of them is ever leased.
void Store::insert_shards(int64_t job_id, const std::vector<NewShard>& shards, size_t from, size_t to) {
  auto state = db_.prepare("SELECT state FROM jobs WHERE id=?");
  state.bind(1, job_id);
  const bool cancelled = state.step() && state.int64(0) == v1::CANCELLED;
  auto shard = db_.prepare(
      "INSERT INTO shards(job_id, shard_index, first_episode, episode_count, state) VALUES(?,?,?,?,?)");
  for (size_t i = from; i < to; ++i) {
    shard.bind(1, job_id).bind(2, static_cast<int64_t>(i)).bind(3, shards[i].first_episode);
    shard.bind(4, shards[i].episode_count).bind(5, cancelled ? kCancelled : kPending);
    shard.run();
  }
}

int64_t Store::create_job(const v1::JobSpec& spec, const std::string& family, int64_t episodes,
                          const std::vector<NewShard>& shards, int64_t now_ms) {
  int64_t job_id = 0;
  for (size_t from = 0; from == 0 || from < shards.size(); from += kShardBatch) {
    const size_t to = std::min(shards.size(), from + kShardBatch);
    std::lock_guard lock(mutex_);
    Transaction tx(db_);
    if (from == 0) {
      auto job = db_.prepare(
          "INSERT INTO jobs(name, kind, state, family, spec, shards, episodes, max_attempts, created_ms) "
          "VALUES(?,?,?,?,?,?,?,?,?)");
      job.bind(1, spec.name()).bind(2, static_cast<int>(spec.kind())).bind(3, static_cast<int>(v1::QUEUED));
      job.bind(4, family).bind_blob(5, spec.SerializeAsString()).bind(6, static_cast<int64_t>(shards.size()));
      job.bind(7, episodes).bind(8, spec.max_attempts()).bind(9, now_ms);
      job.run();
      job_id = db_.last_insert_id();
      insert_job_spec_columns(db_, job_id, spec);
    }
    insert_shards(job_id, shards, from, to);
    // The shards of the last batch may all be done already (leased and completed in between).
    if (to == shards.size()) finish_job_if_done(job_id, now_ms);
    tx.commit();
  }
  return job_id;
}

// Jobs whose shards were still going in when the coordinator stopped: the rest are made
// again from the stored spec (shard i covers episodes i*shard_size onwards, as SubmitJob cuts them).
void Store::complete_interrupted_jobs() {
  std::lock_guard lock(mutex_);
  struct Interrupted {
    int64_t id, shards, inserted, episodes;
  };
  std::vector<Interrupted> jobs;
  {
    auto st = db_.prepare(
        "SELECT j.id, j.shards, COALESCE((SELECT SUM(c.shards) FROM job_shard_counts c WHERE c.job_id=j.id), 0), "
        "j.episodes FROM jobs j WHERE j.shards > COALESCE((SELECT SUM(c.shards) FROM job_shard_counts c WHERE c.job_id=j.id), 0)");
    while (st.step()) jobs.push_back({st.int64(0), st.int64(1), st.int64(2), st.int64(3)});
  }
  for (const Interrupted& j : jobs) {
    const auto spec = [&] {
      auto st = db_.prepare("SELECT spec FROM jobs WHERE id=?");
      st.bind(1, j.id);
      st.step();
      v1::JobSpec s;
      if (!s.ParseFromString(st.text(0)) || s.shard_size() <= 0)
        throw std::runtime_error("job " + std::to_string(j.id) + ": stored spec is corrupt");
      return s;
    }();
    std::vector<NewShard> shards;
    for (int64_t first = 0; first < j.episodes; first += spec.shard_size())
      shards.push_back({first, static_cast<int32_t>(std::min<int64_t>(spec.shard_size(), j.episodes - first))});
    if (static_cast<int64_t>(shards.size()) != j.shards)
      throw std::runtime_error("job " + std::to_string(j.id) + ": " + std::to_string(j.shards) + " shards stored, its spec makes " +
                               std::to_string(shards.size()));
    for (auto from = static_cast<size_t>(j.inserted); from < shards.size(); from += kShardBatch) {
      Transaction tx(db_);
      insert_shards(j.id, shards, from, std::min(shards.size(), from + kShardBatch));
      tx.commit();
    }
  }
}

QueueCounts Store::queued() {
  const auto read = readers_->take();
  Database& db = read.db();
  const ReadTransaction snapshot(db);
  QueueCounts q;
  auto jobs = db.prepare("SELECT COUNT(*) FROM jobs WHERE state IN (?,?)");
  jobs.bind(1, static_cast<int>(v1::QUEUED)).bind(2, static_cast<int>(v1::RUNNING));
  jobs.step();
  q.jobs = jobs.int64(0);
  auto shards = db.prepare("SELECT COALESCE(SUM(shards), 0) FROM job_shard_counts WHERE state IN (?,?)");
  shards.bind(1, kPending).bind(2, kLeased);
  shards.step();
  q.shards = shards.int64(0);
  return q;
}

std::optional<v1::JobSpec> Store::job_spec(int64_t job_id) {
  const auto read = readers_->take();
  Database& db = read.db();
  auto st = db.prepare("SELECT spec FROM jobs WHERE id=?");
  st.bind(1, job_id);
  if (!st.step()) return std::nullopt;
  v1::JobSpec spec;
  if (!spec.ParseFromString(st.text(0))) throw std::runtime_error("job " + std::to_string(job_id) + ": stored spec is corrupt");
  return spec;
}

std::optional<v1::JobStatus> Store::job_status(int64_t job_id) {
  const auto read = readers_->take();
  const ReadTransaction snapshot(read.db());  // the job's row and its counts as of one commit
  return job_status_in(read.db(), job_id);
}

std::optional<v1::JobStatus> Store::job_status_in(Database& db, int64_t job_id) {
  auto job = db.prepare(
      "SELECT name, kind, state, shards, episodes, created_ms, started_ms, finished_ms FROM jobs WHERE id=?");
  job.bind(1, job_id);
  if (!job.step()) return std::nullopt;
  v1::JobStatus s;
  s.set_job_id(job_id);
  s.set_name(job.text(0));
  s.set_kind(static_cast<v1::JobKind>(job.int64(1)));
  s.set_state(static_cast<v1::JobState>(job.int64(2)));
  s.set_shards_total(static_cast<int32_t>(job.int64(3)));
  s.set_episodes_total(job.int64(4));
  s.set_created_ms(job.int64(5));
  s.set_started_ms(job.is_null(6) ? 0 : job.int64(6));
  s.set_finished_ms(job.is_null(7) ? 0 : job.int64(7));

  // Counts kept per job and state by triggers (migration 7): a few rows, however many shards
  // the job has, so a poll costs the same for a job of ten shards and one of a million.
  auto counts = db.prepare("SELECT state, shards, episodes FROM job_shard_counts WHERE job_id=?");
  counts.bind(1, job_id);
  while (counts.step()) {
    const auto n = static_cast<int32_t>(counts.int64(1));
    switch (counts.int64(0)) {
      case kPending: s.set_shards_pending(n); break;
      case kLeased: s.set_shards_leased(n); break;
      case kCompleted: s.set_shards_completed(n); s.set_episodes_done(counts.int64(2)); break;
      case kFailed: s.set_shards_failed(n); break;
      default: break;
    }
  }
  auto errors = db.prepare(
      "SELECT shard_index, attempt, worker_id, outcome, error FROM attempts WHERE job_id=? AND error IS NOT NULL "
      "ORDER BY ended_ms DESC LIMIT 20");
  errors.bind(1, job_id);
  while (errors.step())
    s.add_errors("shard " + std::to_string(errors.int64(0)) + " attempt " + std::to_string(errors.int64(1)) +
                 " (worker " + std::to_string(errors.int64(2)) + ", " + errors.text(3) + "): " + errors.text(4));
  auto files = db.prepare("SELECT files FROM job_file_counts WHERE job_id=?");
  files.bind(1, job_id);
  s.set_shard_files(files.step() ? files.int64(0) : 0);
  if (s.started_ms() > 0) {
    const int64_t end = s.finished_ms() > 0 ? s.finished_ms() : wall_now_ms();
    const double seconds = std::max<int64_t>(1, end - s.started_ms()) / 1000.0;
    s.set_episodes_per_second(static_cast<double>(s.episodes_done()) / seconds);
  }
  return s;
}

std::vector<v1::JobStatus> Store::list_jobs(int limit) {
  const auto read = readers_->take();
  Database& db = read.db();
  const ReadTransaction snapshot(db);
  std::vector<int64_t> ids;
  auto st = db.prepare("SELECT id FROM jobs ORDER BY id DESC LIMIT ?");
  st.bind(1, static_cast<int64_t>(limit > 0 ? limit : 100));
  while (st.step()) ids.push_back(st.int64(0));
  std::vector<v1::JobStatus> out;
  for (int64_t id : ids) out.push_back(*job_status_in(db, id));
  return out;
}

bool Store::cancel_job(int64_t job_id, int64_t now_ms) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  auto exists = db_.prepare("SELECT state FROM jobs WHERE id=?");
  exists.bind(1, job_id);
  if (!exists.step()) return false;
  auto job = db_.prepare("UPDATE jobs SET state=?, finished_ms=? WHERE id=? AND state IN (?,?)");
  job.bind(1, static_cast<int>(v1::CANCELLED)).bind(2, now_ms).bind(3, job_id);
  job.bind(4, static_cast<int>(v1::QUEUED)).bind(5, static_cast<int>(v1::RUNNING));
  job.run();
  auto shards = db_.prepare("UPDATE shards SET state=?, lease_expires_ms=NULL WHERE job_id=? AND state IN (?,?)");
  shards.bind(1, kCancelled).bind(2, job_id).bind(3, kPending).bind(4, kLeased);
  shards.run();
  auto attempts = db_.prepare("UPDATE attempts SET outcome='cancelled', ended_ms=? WHERE job_id=? AND outcome='running'");
  attempts.bind(1, now_ms).bind(2, job_id);
  attempts.run();
  tx.commit();
  return true;
}

int64_t Store::register_worker(const std::string& name, int threads, int64_t now_ms) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare("INSERT INTO workers(name, threads, registered_ms, last_heartbeat_ms) VALUES(?,?,?,?)");
  st.bind(1, name).bind(2, threads).bind(3, now_ms).bind(4, now_ms);
  st.run();
  return db_.last_insert_id();
}

bool Store::touch_worker(int64_t worker_id, int64_t now_ms) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare("UPDATE workers SET last_heartbeat_ms=? WHERE id=?");
  st.bind(1, now_ms).bind(2, worker_id);
  st.run();
  return db_.changes() == 1;
}

std::vector<WorkerInfo> Store::workers() {
  const auto read = readers_->take();
  Database& db = read.db();
  std::vector<WorkerInfo> out;
  auto st = db.prepare("SELECT id, name, threads, last_heartbeat_ms FROM workers ORDER BY id");
  while (st.step()) out.push_back({st.int64(0), st.text(1), static_cast<int>(st.int64(2)), st.int64(3)});
  return out;
}

std::optional<Lease> Store::lease_next(int64_t worker_id, int64_t now_ms, int64_t lease_ms) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  auto pick = db_.prepare(
      "SELECT job_id, shard_index, first_episode, episode_count, attempts FROM shards WHERE state=? "
      "ORDER BY job_id, shard_index LIMIT 1");
  pick.bind(1, kPending);
  if (!pick.step()) return std::nullopt;  // the transaction rolls back: nothing was written
  Lease lease;
  lease.ref.set_job_id(pick.int64(0));
  lease.ref.set_shard_index(static_cast<int32_t>(pick.int64(1)));
  lease.ref.set_attempt(static_cast<int32_t>(pick.int64(4) + 1));
  lease.first_episode = pick.int64(2);
  lease.episode_count = static_cast<int32_t>(pick.int64(3));
  lease.expires_ms = now_ms + lease_ms;

  auto take = db_.prepare(
      "UPDATE shards SET state=?, attempts=?, worker_id=?, lease_expires_ms=? WHERE job_id=? AND shard_index=?");
  take.bind(1, kLeased).bind(2, lease.ref.attempt()).bind(3, worker_id).bind(4, lease.expires_ms);
  take.bind(5, lease.ref.job_id()).bind(6, lease.ref.shard_index());
  take.run();
  auto attempt = db_.prepare("INSERT INTO attempts(job_id, shard_index, attempt, worker_id, started_ms) VALUES(?,?,?,?,?)");
  attempt.bind(1, lease.ref.job_id()).bind(2, lease.ref.shard_index()).bind(3, lease.ref.attempt());
  attempt.bind(4, worker_id).bind(5, now_ms);
  attempt.run();
  auto job = db_.prepare("UPDATE jobs SET state=?, started_ms=COALESCE(started_ms, ?) WHERE id=? AND state=?");
  job.bind(1, static_cast<int>(v1::RUNNING)).bind(2, now_ms).bind(3, lease.ref.job_id()).bind(4, static_cast<int>(v1::QUEUED));
  job.run();
  tx.commit();
  return lease;
}

bool Store::extend_lease(const v1::ShardRef& ref, int64_t worker_id, int64_t now_ms, int64_t lease_ms) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare(
      "UPDATE shards SET lease_expires_ms=? WHERE job_id=? AND shard_index=? AND state=? AND attempts=? AND worker_id=?");
  st.bind(1, now_ms + lease_ms).bind(2, ref.job_id()).bind(3, ref.shard_index()).bind(4, kLeased);
  st.bind(5, ref.attempt()).bind(6, worker_id);
  st.run();
  return db_.changes() == 1;
}

void Store::end_attempt(const v1::ShardRef& ref, const char* outcome, const std::string& error, int64_t now_ms) {
  auto st = db_.prepare(
      "UPDATE attempts SET outcome=?, ended_ms=?, error=COALESCE(?, error) WHERE job_id=? AND shard_index=? AND attempt=?");
  st.bind(1, std::string_view(outcome)).bind(2, now_ms);
  if (error.empty()) st.bind_null(3); else st.bind(3, error);
  st.bind(4, ref.job_id()).bind(5, ref.shard_index()).bind(6, ref.attempt());
  st.run();
}

void Store::finish_job_if_done(int64_t job_id, int64_t now_ms) {
  // Index lookups (state, job_id) only: this runs at every completion, and a
  // job may have many thousands of shards.
  // A job whose shards are still going in (create_job's batches) is not done either.
  auto st = db_.prepare(
      "SELECT EXISTS(SELECT 1 FROM shards WHERE state=? AND job_id=?) OR "
      "EXISTS(SELECT 1 FROM shards WHERE state=? AND job_id=?) OR "
      "(SELECT shards FROM jobs WHERE id=?) > COALESCE((SELECT SUM(shards) FROM job_shard_counts WHERE job_id=?), 0), "
      "EXISTS(SELECT 1 FROM shards WHERE state=? AND job_id=?)");
  st.bind(1, kPending).bind(2, job_id).bind(3, kLeased).bind(4, job_id).bind(5, job_id).bind(6, job_id);
  st.bind(7, kFailed).bind(8, job_id);
  st.step();
  if (st.int64(0) != 0) return;
  const int state = st.int64(1) != 0 ? v1::FAILED : v1::DONE;
  auto job = db_.prepare("UPDATE jobs SET state=?, finished_ms=? WHERE id=? AND state<>? AND state<>?");
  job.bind(1, state).bind(2, now_ms).bind(3, job_id).bind(4, static_cast<int>(v1::CANCELLED)).bind(5, state);
  job.run();
}

int Store::expire_leases(int64_t now_ms) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  struct Expired {
    v1::ShardRef ref;
    int64_t worker_id;
    int failures, max_attempts;
  };
  std::vector<Expired> expired;
  {
    auto st = db_.prepare(
        "SELECT s.job_id, s.shard_index, s.attempts, s.worker_id, s.failures, j.max_attempts FROM shards s "
        "JOIN jobs j ON j.id=s.job_id WHERE s.state=? AND s.lease_expires_ms<?");
    st.bind(1, kLeased).bind(2, now_ms);
    while (st.step()) {
      Expired e;
      e.ref.set_job_id(st.int64(0));
      e.ref.set_shard_index(static_cast<int32_t>(st.int64(1)));
      e.ref.set_attempt(static_cast<int32_t>(st.int64(2)));
      e.worker_id = st.int64(3);
      e.failures = static_cast<int>(st.int64(4)) + 1;
      e.max_attempts = static_cast<int>(st.int64(5));
      expired.push_back(e);
    }
  }
  std::set<int64_t> jobs;
  for (const auto& e : expired) {
    auto st = db_.prepare(
        "UPDATE shards SET state=?, failures=?, worker_id=NULL, lease_expires_ms=NULL WHERE job_id=? AND shard_index=?");
    st.bind(1, e.failures >= e.max_attempts ? kFailed : kPending).bind(2, e.failures);
    st.bind(3, e.ref.job_id()).bind(4, e.ref.shard_index());
    st.run();
    end_attempt(e.ref, "expired", "lease expired: worker " + std::to_string(e.worker_id) + " stopped heartbeating", now_ms);
    jobs.insert(e.ref.job_id());
  }
  for (int64_t job : jobs) finish_job_if_done(job, now_ms);
  tx.commit();
  return static_cast<int>(expired.size());
}

CompletionCheck Store::check_completion_in(Database& db, const v1::ShardRef& ref, int64_t worker_id) {
  CompletionCheck check;
  auto shard = db.prepare(
      "SELECT s.state, s.attempts, s.first_episode, s.episode_count, j.kind, a.worker_id FROM shards s "
      "JOIN jobs j ON j.id=s.job_id LEFT JOIN attempts a ON a.job_id=s.job_id AND a.shard_index=s.shard_index "
      "AND a.attempt=? WHERE s.job_id=? AND s.shard_index=?");
  shard.bind(1, ref.attempt()).bind(2, ref.job_id()).bind(3, ref.shard_index());
  if (!shard.step()) {
    check.message = "no shard " + std::to_string(ref.shard_index()) + " in job " + std::to_string(ref.job_id());
    return check;
  }
  const int state = static_cast<int>(shard.int64(0));
  const int64_t attempts = shard.int64(1);
  check.first_episode = shard.int64(2);
  check.episode_count = static_cast<int32_t>(shard.int64(3));
  check.kind = static_cast<v1::JobKind>(shard.int64(4));
  if (ref.attempt() < 1 || ref.attempt() > attempts || shard.is_null(5)) {
    check.message = "attempt " + std::to_string(ref.attempt()) + " was never leased";
  } else if (shard.int64(5) != worker_id) {
    // A late result of an expired lease is still taken from the worker that held it,
    // never from another one.
    check.message = "attempt " + std::to_string(ref.attempt()) + " was leased to worker " +
                    std::to_string(shard.int64(5)) + ", not worker " + std::to_string(worker_id);
  } else if (state == kCompleted) {
    check.outcome = CompleteOutcome::Duplicate;
    check.message = "shard already completed; this result was dropped";
  } else if (state == kCancelled) {
    check.message = "the job was cancelled";
  } else if (state == kFailed) {
    check.message = "the shard already failed (its attempts are used up)";
  } else {
    check.outcome = CompleteOutcome::Accepted;
  }
  return check;
}

CompletionCheck Store::check_completion(const v1::ShardRef& ref, int64_t worker_id) {
  const auto read = readers_->take();
  return check_completion_in(read.db(), ref, worker_id);
}

CompleteResult Store::complete_shard(const v1::ShardRef& ref, int64_t worker_id, const std::vector<v1::EpisodeRow>& rows,
                                     const std::optional<ShardFile>& file, int64_t now_ms) {
  // The shard file is written and synced before the transaction that records it, and outside
  // the mutex: a slow or full disk holds up no other call, and a crash in between leaves only a
  // file nothing refers to. Its name carries the attempt, so two attempts never share a file.
  std::string relative;
  std::filesystem::path written;
  if (file) {
    if (const auto pre = check_completion(ref, worker_id); pre.outcome != CompleteOutcome::Accepted) {
      if (pre.outcome == CompleteOutcome::Rejected) return {CompleteOutcome::Rejected, pre.message};
    } else {
      relative = "job-" + std::to_string(ref.job_id()) + "/shard-" + std::to_string(ref.shard_index()) + "-a" +
                 std::to_string(ref.attempt()) + "-" + std::filesystem::path(file->name).filename().string();
      written = std::filesystem::path(files_dir()) / relative;
      std::filesystem::create_directories(written.parent_path());
      write_file_atomically(written, file->data);
    }
  }
  // Removes the file again when the transaction does not take it.
  struct Unreferenced {
    std::filesystem::path path;
    bool keep = false;
    ~Unreferenced() {
      std::error_code ec;
      if (!keep && !path.empty()) std::filesystem::remove(path, ec);
    }
  } unreferenced{written};
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  const CompletionCheck check = check_completion_in(db_, ref, worker_id);
  const int64_t first = check.first_episode, count = check.episode_count;
  const auto kind = check.kind;
  if (check.outcome == CompleteOutcome::Rejected) return {CompleteOutcome::Rejected, check.message};
  if (check.outcome == CompleteOutcome::Duplicate) {
    auto counter = db_.prepare(
        "INSERT INTO counters(name, value) VALUES('duplicate_completions', 1) "
        "ON CONFLICT(name) DO UPDATE SET value=value+1");
    counter.run();
    tx.commit();
    return {CompleteOutcome::Duplicate, check.message};
  }

  if (kind == v1::EVAL) {
    if (static_cast<int64_t>(rows.size()) != count)
      return {CompleteOutcome::Rejected, "expected " + std::to_string(count) + " rows, got " + std::to_string(rows.size())};
    std::set<int64_t> seen;
    for (const auto& r : rows)
      if (r.episode_index() < first || r.episode_index() >= first + count || !seen.insert(r.episode_index()).second)
        return {CompleteOutcome::Rejected, "row for episode " + std::to_string(r.episode_index()) +
                                               " is outside the shard or repeated"};
  } else if (!file) {
    return {CompleteOutcome::Rejected, "a datagen shard needs its shard file"};
  }

  auto insert = db_.prepare(
      "INSERT INTO episodes(job_id, episode_index, shard_index, attempt, worker_id, solver, model_hash, family, map_name, "
      "map_hash, agents, seed, csr, isr, soc, makespan, steps, wall_ms, instance_scheme) "
      "VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
  // The metric aggregates move in the same transaction as the rows they sum.
  struct Group {
    int64_t episodes = 0;
    double csr = 0, isr = 0;
  };
  std::map<std::tuple<std::string, std::string, std::string, int, std::string>, Group> groups;
  for (const auto& r : rows) {
    const std::string scheme = r.instance_scheme().empty() ? std::string(kLegacyInstanceScheme) : r.instance_scheme();
    Group& g = groups[{r.family(), r.solver(), r.model_hash(), r.agents(), scheme}];
    ++g.episodes, g.csr += r.csr(), g.isr += r.isr();
  }
  auto group = db_.prepare(
      "INSERT INTO episode_groups(job_id, family, solver, model_hash, agents, instance_scheme, episodes, csr_sum, isr_sum) "
      "VALUES(?,?,?,?,?,?,?,?,?) ON CONFLICT(job_id, family, solver, model_hash, agents, instance_scheme) DO UPDATE SET "
      "episodes=episodes+excluded.episodes, csr_sum=csr_sum+excluded.csr_sum, isr_sum=isr_sum+excluded.isr_sum");
  for (const auto& [key, g] : groups) {
    const auto& [family, solver, model, agents, scheme] = key;
    group.bind(1, ref.job_id()).bind(2, family).bind(3, solver).bind(4, model).bind(5, agents);
    group.bind(6, scheme).bind(7, g.episodes).bind(8, g.csr).bind(9, g.isr);
    group.run();
  }
  for (const auto& r : rows) {
    insert.bind(1, ref.job_id()).bind(2, r.episode_index()).bind(3, ref.shard_index()).bind(4, ref.attempt());
    insert.bind(5, worker_id).bind(6, r.solver()).bind(7, r.model_hash()).bind(8, r.family()).bind(9, r.map_name());
    insert.bind(10, r.map_hash()).bind(11, r.agents()).bind(12, static_cast<int64_t>(r.seed()));
    insert.bind(13, r.csr()).bind(14, r.isr()).bind(15, static_cast<int64_t>(r.soc())).bind(16, r.makespan());
    insert.bind(17, r.steps()).bind(18, r.wall_ms());
    // A worker built before the field existed sends none: it drew the old way.
    insert.bind(19, r.instance_scheme().empty() ? std::string(kLegacyInstanceScheme) : r.instance_scheme());
    insert.run();
  }
  if (file) {
    if (written.empty()) return {CompleteOutcome::Rejected, "the shard changed while its file was written; send it again"};
    auto st = db_.prepare(
        "INSERT INTO shard_files(job_id, shard_index, name, path, size, sha256) VALUES(?,?,?,?,?,?) "
        "ON CONFLICT(job_id, shard_index) DO UPDATE SET name=excluded.name, path=excluded.path, size=excluded.size, "
        "sha256=excluded.sha256");  // an update, not a delete and insert: job_file_counts stays right
    st.bind(1, ref.job_id()).bind(2, ref.shard_index()).bind(3, file->name).bind(4, relative);
    st.bind(5, static_cast<int64_t>(file->data.size())).bind(6, file->sha256);
    st.run();
  }
  auto done = db_.prepare(
      "UPDATE shards SET state=?, completed_attempt=?, completed_ms=?, worker_id=?, lease_expires_ms=NULL "
      "WHERE job_id=? AND shard_index=?");
  done.bind(1, kCompleted).bind(2, ref.attempt()).bind(3, now_ms).bind(4, worker_id);
  done.bind(5, ref.job_id()).bind(6, ref.shard_index());
  done.run();
  end_attempt(ref, "completed", "", now_ms);
  // Another attempt still running on this shard (its lease had expired) is now moot.
  auto others = db_.prepare(
      "UPDATE attempts SET outcome='superseded', ended_ms=? WHERE job_id=? AND shard_index=? AND outcome='running'");
  others.bind(1, now_ms).bind(2, ref.job_id()).bind(3, ref.shard_index());
  others.run();
  finish_job_if_done(ref.job_id(), now_ms);
  tx.commit();
  unreferenced.keep = true;
  return {CompleteOutcome::Accepted, "stored " + std::to_string(rows.size()) + " rows"};
}

bool Store::fail_shard(const v1::ShardRef& ref, int64_t worker_id, const std::string& error, bool give_back,
                       int64_t now_ms) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  auto shard = db_.prepare(
      "SELECT s.state, s.attempts, s.worker_id, s.failures, j.max_attempts FROM shards s JOIN jobs j ON j.id=s.job_id "
      "WHERE s.job_id=? AND s.shard_index=?");
  shard.bind(1, ref.job_id()).bind(2, ref.shard_index());
  if (!shard.step()) return false;
  if (shard.int64(0) != kLeased || shard.int64(1) != ref.attempt() || shard.is_null(2) || shard.int64(2) != worker_id)
    return false;
  const int failures = static_cast<int>(shard.int64(3)) + (give_back ? 0 : 1);
  const int next = !give_back && failures >= shard.int64(4) ? kFailed : kPending;
  auto st = db_.prepare(
      "UPDATE shards SET state=?, failures=?, worker_id=NULL, lease_expires_ms=NULL WHERE job_id=? AND shard_index=?");
  st.bind(1, next).bind(2, failures).bind(3, ref.job_id()).bind(4, ref.shard_index());
  st.run();
  end_attempt(ref, give_back ? "returned" : "failed", give_back ? std::string() : error, now_ms);
  finish_job_if_done(ref.job_id(), now_ms);
  tx.commit();
  return true;
}

std::vector<v1::EpisodeRow> Store::rows_after(int64_t job_id, int64_t after, int limit) {
  const auto read = readers_->take();
  Database& db = read.db();
  auto st = db.prepare(
      "SELECT episode_index, shard_index, solver, model_hash, family, map_name, map_hash, agents, seed, csr, isr, soc, "
      "makespan, steps, wall_ms, instance_scheme FROM episodes WHERE job_id=? AND episode_index>? ORDER BY episode_index "
      "LIMIT ?");
  st.bind(1, job_id).bind(2, after).bind(3, static_cast<int64_t>(limit));
  std::vector<v1::EpisodeRow> out;
  while (st.step()) {
    v1::EpisodeRow& r = out.emplace_back();
    r.set_episode_index(st.int64(0));
    r.set_shard_index(static_cast<int32_t>(st.int64(1)));
    r.set_solver(st.text(2));
    r.set_model_hash(st.text(3));
    r.set_family(st.text(4));
    r.set_map_name(st.text(5));
    r.set_map_hash(st.text(6));
    r.set_agents(static_cast<int32_t>(st.int64(7)));
    r.set_seed(static_cast<uint64_t>(st.int64(8)));
    r.set_csr(st.real(9));
    r.set_isr(st.real(10));
    r.set_soc(st.int64(11));
    r.set_makespan(static_cast<int32_t>(st.int64(12)));
    r.set_steps(static_cast<int32_t>(st.int64(13)));
    r.set_wall_ms(st.real(14));
    r.set_instance_scheme(st.text(15));
  }
  return out;
}

int64_t Store::row_count(int64_t job_id) {
  const auto read = readers_->take();
  Database& db = read.db();
  auto st = db.prepare("SELECT COUNT(*) FROM episodes WHERE job_id=?");
  st.bind(1, job_id);
  st.step();
  return st.int64(0);
}

std::optional<std::string> Store::shard_file_path(int64_t job_id, int shard_index) {
  const auto read = readers_->take();
  Database& db = read.db();
  auto st = db.prepare("SELECT path FROM shard_files WHERE job_id=? AND shard_index=?");
  st.bind(1, job_id).bind(2, shard_index);
  if (!st.step()) return std::nullopt;
  return (std::filesystem::path(files_dir()) / st.text(0)).string();
}

ModelUpload::ModelUpload(const std::string& models_dir) : file_(incoming_model(models_dir)) {}

void ModelUpload::add(std::string_view chunk) {
  if (!digest_.empty()) throw std::logic_error("ModelUpload::add after sha256()");
  file_.write(chunk);
  hash_.update(chunk);
}

const std::string& ModelUpload::sha256() {
  if (digest_.empty()) digest_ = hash_.hex();
  return digest_;
}

bool Store::has_model(const std::string& sha256) {
  const auto read = readers_->take();
  auto st = read.db().prepare("SELECT 1 FROM model_files WHERE sha256=?");
  st.bind(1, sha256);
  return st.step();
}

void Store::add_model(ModelUpload& upload, int64_t now_ms) {
  const std::string& sha256 = upload.sha256();
  // The file is in place (synced, renamed, its folder synced) before the row that names it goes
  // in, so a row never names a missing file; a crash in between leaves a file a later upload of
  // the same model renames over. Outside the writer's mutex: a slow disk holds up no other call.
  upload.file_.commit_as(std::filesystem::path(models_dir()) / sha256);
  std::lock_guard lock(mutex_);
  auto st = db_.prepare("INSERT OR IGNORE INTO model_files(sha256, size, created_ms) VALUES(?,?,?)");
  st.bind(1, sha256).bind(2, upload.size()).bind(3, now_ms);
  st.run();
}

std::optional<StoredModel> Store::model_file(const std::string& sha256) {
  const auto read = readers_->take();
  auto st = read.db().prepare("SELECT sha256, size FROM model_files WHERE sha256=?");
  st.bind(1, sha256);
  if (!st.step()) return std::nullopt;
  // The name from the row, never the caller's text: only a stored hash becomes a path.
  return StoredModel{models_dir() + "/" + st.text(0), st.int64(1)};
}

std::optional<std::string> Store::model(const std::string& sha256) {
  const auto stored = model_file(sha256);
  if (!stored) return std::nullopt;
  std::ifstream in(stored->path, std::ios::binary);
  std::string data(static_cast<size_t>(stored->size), '\0');
  if (!in.read(data.data(), static_cast<std::streamsize>(data.size())))
    throw std::runtime_error("model " + sha256 + ": cannot read " + std::to_string(stored->size) + " bytes from " +
                             stored->path);
  return data;
}

// Models an older coordinator kept inside the database (before migration 8): each is written out
// a chunk at a time, then its row moves from models to model_files in one transaction. Also
// removes what the uploads in progress of a killed coordinator left (they are never resumed).
void Store::move_models_to_files() {
  // Another process may have the file open (mapfw report --db beside a running coordinator):
  // only the uploads of processes that have ended are removed.
  std::error_code ec;
  if (std::filesystem::is_directory(models_dir(), ec))
    for (const auto& entry : std::filesystem::directory_iterator(models_dir(), ec))
      if (left_by_an_ended_process(entry.path().filename().string())) std::filesystem::remove(entry.path(), ec);
  struct Old {
    int64_t rowid;
    std::string sha256;
    int64_t size, created_ms;
  };
  std::vector<Old> old;
  {
    auto st = db_.prepare("SELECT rowid, sha256, size, created_ms FROM models ORDER BY rowid");
    while (st.step()) old.push_back({st.int64(0), st.text(1), st.int64(2), st.int64(3)});
  }
  for (const Old& m : old) {
    if (m.sha256.size() != 64 || m.sha256.find_first_not_of("0123456789abcdef") != std::string::npos)
      throw std::runtime_error(path() + ": stored model '" + m.sha256.substr(0, 80) + "' is not named by a SHA-256");
    std::filesystem::create_directories(models_dir());
    AtomicFile file(std::filesystem::path(models_dir()) / m.sha256);
    db_.read_blob("models", "data", m.rowid, [&](std::string_view bytes) { file.write(bytes); });
    file.commit();
    Transaction tx(db_);
    auto put = db_.prepare("INSERT OR IGNORE INTO model_files(sha256, size, created_ms) VALUES(?,?,?)");
    put.bind(1, m.sha256).bind(2, m.size).bind(3, m.created_ms);
    put.run();
    auto drop = db_.prepare("DELETE FROM models WHERE rowid=?");
    drop.bind(1, m.rowid);
    drop.run();
    tx.commit();
  }
}

int64_t Store::row_changes() {
  // SQLite's own counter of the writer's connection (which serialises calls on it): no need
  // to wait for the store's mutex, and so for a write in progress.
  return db_.total_changes();
}

void Store::add_counter(const std::string& name, int64_t delta) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare(
      "INSERT INTO counters(name, value) VALUES(?, ?) ON CONFLICT(name) DO UPDATE SET value=value+excluded.value");
  st.bind(1, name).bind(2, delta);
  st.run();
}

int64_t Store::counter(const std::string& name) {
  const auto read = readers_->take();
  Database& db = read.db();
  auto st = db.prepare("SELECT value FROM counters WHERE name=?");
  st.bind(1, name);
  return st.step() ? st.int64(0) : 0;
}

std::vector<ShardStateCount> Store::shard_state_counts() {
  const auto read = readers_->take();
  Database& db = read.db();
  const ReadTransaction snapshot(db);
  std::vector<ShardStateCount> out;
  // A finished job's counts never change: counted once and kept, so a scrape counts only
  // the shards of jobs still running.
  auto jobs = db.prepare("SELECT id, state FROM jobs ORDER BY id");
  auto count = db.prepare("SELECT state, shards FROM job_shard_counts WHERE job_id=? AND shards>0 ORDER BY state");
  while (jobs.step()) {
    const int64_t job = jobs.int64(0);
    const auto state = static_cast<v1::JobState>(jobs.int64(1));
    const bool finished = state == v1::DONE || state == v1::FAILED || state == v1::CANCELLED;
    std::lock_guard cache_lock(finished_shard_counts_mutex_);
    auto cached = finished_shard_counts_.find(job);
    if (cached == finished_shard_counts_.end()) {
      std::vector<ShardStateCount> counts;
      count.bind(1, job);
      while (count.step()) counts.push_back({job, shard_state_label(static_cast<int>(count.int64(0))), count.int64(1)});
      count.reset();
      if (!finished) {
        out.insert(out.end(), counts.begin(), counts.end());
        continue;
      }
      cached = finished_shard_counts_.emplace(job, std::move(counts)).first;
    }
    out.insert(out.end(), cached->second.begin(), cached->second.end());
  }
  return out;
}

std::vector<SuccessRate> Store::success_rates() {
  const auto read = readers_->take();
  Database& db = read.db();
  std::vector<SuccessRate> out;
  auto st = db.prepare(
      "SELECT job_id, family, solver, model_hash, agents, episodes, csr_sum, isr_sum, instance_scheme "
      "FROM episode_groups ORDER BY job_id, family, solver, model_hash, agents, instance_scheme");
  while (st.step())
    out.push_back({st.int64(0), st.text(1), st.text(2), st.text(3), static_cast<int>(st.int64(4)), st.int64(5), st.real(6),
                   st.real(7), st.text(8)});
  return out;
}

std::vector<LeaseAge> Store::lease_ages() {
  const auto read = readers_->take();
  Database& db = read.db();
  std::vector<LeaseAge> out;
  // Leased shards through the state index, each joined with its current attempt (primary key).
  auto st = db.prepare(
      "SELECT s.job_id, s.worker_id, COUNT(*), MIN(a.started_ms) FROM shards s JOIN attempts a "
      "ON a.job_id=s.job_id AND a.shard_index=s.shard_index AND a.attempt=s.attempts "
      "WHERE s.state=? GROUP BY s.job_id, s.worker_id ORDER BY s.job_id, s.worker_id");
  st.bind(1, kLeased);
  while (st.step()) out.push_back({st.int64(0), st.int64(1), st.int64(2), st.int64(3)});
  return out;
}

int64_t Store::total_rows() {
  const auto read = readers_->take();
  Database& db = read.db();
  auto st = db.prepare("SELECT COALESCE(SUM(episodes), 0) FROM episode_groups");
  st.step();
  return st.int64(0);
}

}  // namespace mapfw::storage
