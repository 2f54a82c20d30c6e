#include "mapfw/worker/worker.hpp"

#include <unistd.h>

#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "mapfw/core/atomic_file.hpp"
#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/core/sha256.hpp"
#include "mapfw/proto/job_spec.hpp"
#include "mapfw/proto/security.hpp"
#include "mapfw/v1/service.grpc.pb.h"
#include "mapfw/worker/datagen_runner.hpp"
#include "mapfw/worker/shard_runner.hpp"

namespace mapfw::worker {
namespace {

constexpr int kRowsPerMessage = 512;
constexpr size_t kFileChunkBytes = 1 << 20;

std::string default_name() {
  char host[256] = {0};
  gethostname(host, sizeof(host) - 1);
  return std::string(host) + ":" + std::to_string(getpid());
}

bool transient(const grpc::Status& s) {
  return s.error_code() == grpc::StatusCode::UNAVAILABLE || s.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED ||
         s.error_code() == grpc::StatusCode::DATA_LOSS || s.error_code() == grpc::StatusCode::CANCELLED ||
         s.error_code() == grpc::StatusCode::INTERNAL || s.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED;
}

std::string key_of(const v1::ShardRef& r) {
  return std::to_string(r.job_id()) + "/" + std::to_string(r.shard_index()) + "/" + std::to_string(r.attempt());
}

}  // namespace

struct Worker::Impl {
  explicit Impl(WorkerOptions o) : options(std::move(o)) {
    if (options.name.empty()) options.name = default_name();
    if (options.cache_dir.empty())
      options.cache_dir = (std::filesystem::temp_directory_path() / "mapfw-worker-cache").string();
    options.threads = std::max(1, options.threads);
    stub = v1::Work::NewStub(proto::make_channel(options.coordinator, options.tls));
  }

  WorkerOptions options;
  std::unique_ptr<v1::Work::Stub> stub;
  std::atomic<bool> stopping{false};
  std::mutex wait_mutex;
  std::condition_variable wake;
  std::string fatal;  // set once; ends run()

  std::mutex id_mutex;
  int64_t worker_id = 0;
  int heartbeat_ms = 1000;

  struct Held {
    v1::ShardRef ref;
    std::atomic<bool> abort{false};
    std::atomic<bool> lost{false};
  };
  std::mutex held_mutex;
  std::map<std::string, Held*> held;

  struct JobCache {
    v1::JobSpec spec;
    proto::JobMaps maps;
  };
  std::mutex jobs_mutex;
  std::map<int64_t, std::shared_ptr<JobCache>> jobs;
  std::mutex models_mutex;
  std::set<std::string> verified_models;  // cached files this process has re-hashed

  mutable std::mutex stats_mutex;
  WorkerStats stats;

  void log(const std::string& line) {
    if (options.log) options.log(line);
  }

  // Sleeps unless stopping; false when woken by stop().
  bool pause(int ms) {
    std::unique_lock lock(wait_mutex);
    return !wake.wait_for(lock, std::chrono::milliseconds(ms), [&] { return stopping.load(); });
  }

  void fail_fatally(const std::string& message) {
    {
      std::lock_guard lock(wait_mutex);
      if (fatal.empty()) fatal = message;
    }
    stop();
  }

  void stop() {
    stopping = true;
    {
      std::lock_guard lock(held_mutex);
      for (auto& [k, h] : held) h->abort = true;
    }
    wake.notify_all();
  }

  int64_t id() {
    std::lock_guard lock(id_mutex);
    return worker_id;
  }

  // Refusals that retrying cannot fix end the worker.
  bool check_fatal(const grpc::Status& s) {
    const bool protocol = s.error_code() == grpc::StatusCode::FAILED_PRECONDITION &&
                          s.error_message().rfind("protocol_version", 0) == 0;
    if (s.error_code() == grpc::StatusCode::UNAUTHENTICATED || protocol) {
      fail_fatally("coordinator refused the worker: " + s.error_message());
      return true;
    }
    return false;
  }

  // Registers (again), retrying with backoff until it succeeds or the worker stops.
  bool register_worker() {
    int backoff = 100;
    while (!stopping) {
      v1::RegisterRequest request;
      request.set_name(options.name.substr(0, proto::kMaxNameTextBytes));
      request.set_threads(options.threads);
      request.set_protocol_version(proto::kProtocolVersion);
      request.set_worker_id(id());
      v1::RegisterReply reply;
      grpc::ClientContext context;
      proto::prepare_call(context, options.token, std::chrono::milliseconds(options.rpc_timeout_ms));
      const auto status = stub->Register(&context, request, &reply);
      if (status.ok()) {
        std::lock_guard lock(id_mutex);
        if (worker_id != reply.worker_id()) log("registered as worker " + std::to_string(reply.worker_id()));
        worker_id = reply.worker_id();
        heartbeat_ms = reply.heartbeat_interval_ms();
        return true;
      }
      if (check_fatal(status)) return false;
      log("coordinator unreachable (" + status.error_message() + "), retrying in " + std::to_string(backoff) + " ms");
      if (!pause(backoff)) return false;
      backoff = std::min(backoff * 2, options.max_backoff_ms);
    }
    return false;
  }

  void heartbeat_loop() {
    while (pause(heartbeat_ms)) {
      v1::HeartbeatRequest request;
      request.set_worker_id(id());
      {
        std::lock_guard lock(held_mutex);
        for (auto& [k, h] : held) *request.add_held() = h->ref;
      }
      v1::HeartbeatReply reply;
      grpc::ClientContext context;
      proto::prepare_call(context, options.token, std::chrono::milliseconds(options.rpc_timeout_ms));
      const auto status = stub->Heartbeat(&context, request, &reply);
      if (!status.ok()) {
        if (check_fatal(status)) return;
        if (status.error_code() == grpc::StatusCode::NOT_FOUND) register_worker();
        continue;  // transient: the next beat tries again
      }
      std::lock_guard lock(held_mutex);
      for (const auto& ref : reply.lost()) {
        auto it = held.find(key_of(ref));
        if (it != held.end()) {
          it->second->lost = true;
          it->second->abort = true;
        }
      }
    }
  }

  std::shared_ptr<JobCache> job(const v1::ShardLease& lease) {
    std::lock_guard lock(jobs_mutex);
    auto& slot = jobs[lease.shard().job_id()];
    if (!slot) {
      if (!lease.has_spec()) throw std::runtime_error("coordinator sent no spec for an unknown job");
      auto cache = std::make_shared<JobCache>();
      cache->spec = proto::with_defaults(lease.spec());  // a job stored by an older coordinator too
      // The coordinator validated it, but a worker runs what arrives over the wire: the same
      // checks here keep a compromised or buggy coordinator from making it spin or allocate.
      cache->maps = proto::validate_job_spec(cache->spec, eval::solver_exists);
      slot = cache;
    }
    proto::check_episode_range(slot->spec, slot->maps.maps.size(), lease.first_episode(), lease.episode_count());
    return slot;
  }

  // The local path of a model, fetched from the coordinator once and checked against its hash.
  // A file already in the cache is re-hashed once per process before it is trusted: the cache
  // is a plain folder that other processes, a full disk or a user may have left damaged.
  std::string model_path(const std::string& sha256) {
    if (!proto::is_model_hash(sha256)) throw std::runtime_error("model hash '" + sha256.substr(0, 80) + "' is not 64 hex digits");
    std::lock_guard lock(models_mutex);
    const auto path = std::filesystem::path(options.cache_dir) / "models" / sha256;
    // Only a plain file counts: a link planted in a shared cache folder is replaced, not followed.
    if (std::filesystem::is_symlink(path) || (std::filesystem::exists(path) && !std::filesystem::is_regular_file(path))) {
      log("cached model " + path.string() + " is not a plain file; fetching it again");
      std::filesystem::remove_all(path);
    }
    if (std::filesystem::exists(path)) {
      if (verified_models.count(sha256)) return path.string();
      const std::string on_disk = sha256_file(path.string()).sha256_hex;
      if (on_disk == sha256) {
        verified_models.insert(sha256);
        return path.string();
      }
      log("cached model " + path.string() + " has hash " + on_disk.substr(0, 12) + ", not its name; fetching it again");
      std::filesystem::remove(path);
    }
    std::filesystem::create_directories(path.parent_path());
    v1::FetchModelRequest request;
    request.set_sha256(sha256);
    grpc::ClientContext context;
    proto::prepare_call(context, options.token, std::chrono::minutes(10));
    auto reader = stub->FetchModel(&context, request);
    Sha256 hash;
    // A temporary file of its own (created exclusively) per fetch: workers on one machine share
    // the cache, and two fetching the same model must not write into each other's file. It is
    // renamed into place only once the hash matches, and removed on any failure.
    AtomicFile out(path);
    v1::ModelChunk chunk;
    int64_t size = 0;
    while (reader->Read(&chunk)) {
      size += static_cast<int64_t>(chunk.data().size());
      if (size > options.max_model_bytes) {
        context.TryCancel();
        throw std::runtime_error("model " + sha256.substr(0, 12) + " is larger than the " +
                                 std::to_string(options.max_model_bytes) + " bytes this worker fetches (--max-model-bytes)");
      }
      out.write(chunk.data().data(), chunk.data().size());
      hash.update(chunk.data());
    }
    const auto status = reader->Finish();
    if (!status.ok()) throw std::runtime_error("fetching model " + sha256 + ": " + status.error_message());
    const std::string got = hash.hex();
    if (got != sha256) throw std::runtime_error("model " + sha256 + " arrived with hash " + got);
    out.commit();
    verified_models.insert(sha256);
    log("fetched model " + sha256.substr(0, 12));
    return path.string();
  }

  grpc::Status send_completion(const v1::ShardRef& ref, const std::vector<v1::EpisodeRow>& rows, const DatagenOutput* file,
                               v1::CompleteReply& reply) {
    grpc::ClientContext context;
    proto::prepare_call(context, options.token, std::chrono::milliseconds(options.rpc_timeout_ms * 6));
    auto writer = stub->CompleteShard(&context, &reply);
    v1::CompleteChunk chunk;
    chunk.mutable_header()->mutable_shard()->CopyFrom(ref);
    chunk.mutable_header()->set_worker_id(id());
    if (file) chunk.mutable_header()->set_file_name(file->file_name);
    bool ok = writer->Write(chunk);
    for (size_t offset = 0; ok && file && offset < file->bytes.size(); offset += kFileChunkBytes) {
      v1::CompleteChunk part;
      part.mutable_file()->set_offset(static_cast<int64_t>(offset));
      part.mutable_file()->set_data(file->bytes.substr(offset, kFileChunkBytes));
      ok = writer->Write(part);
    }
    for (size_t i = 0; ok && i < rows.size(); i += kRowsPerMessage) {
      v1::CompleteChunk batch;
      for (size_t k = i; k < std::min(rows.size(), i + kRowsPerMessage); ++k) *batch.mutable_rows()->add_rows() = rows[k];
      ok = writer->Write(batch);
    }
    if (ok) {
      v1::CompleteChunk trailer;
      trailer.mutable_trailer()->set_row_count(static_cast<int64_t>(rows.size()));
      if (file) {
        trailer.mutable_trailer()->set_file_size(static_cast<int64_t>(file->bytes.size()));
        trailer.mutable_trailer()->set_file_sha256(sha256_hex(file->bytes));
      }
      ok = writer->Write(trailer);
    }
    writer->WritesDone();
    return writer->Finish();
  }

  void fail(const v1::ShardRef& ref, const std::string& error, bool give_back) {
    v1::FailRequest request;
    request.set_worker_id(id());
    *request.mutable_shard() = ref;
    request.set_error(error.substr(0, proto::kMaxErrorTextBytes));
    request.set_give_back(give_back);
    v1::FailReply reply;
    grpc::ClientContext context;
    proto::prepare_call(context, options.token, std::chrono::milliseconds(options.rpc_timeout_ms));
    stub->FailShard(&context, request, &reply);  // best effort: an unrecorded failure expires as a lease
  }

  void process(const v1::ShardLease& lease) {
    Held slot;
    slot.ref = lease.shard();
    const std::string key = key_of(slot.ref);
    {
      std::lock_guard lock(held_mutex);
      held[key] = &slot;
      if (stopping) slot.abort = true;
    }
    auto release = [&] {
      std::lock_guard lock(held_mutex);
      held.erase(key);
    };
    std::vector<v1::EpisodeRow> rows;
    std::optional<DatagenOutput> file;
    try {
      auto cache = job(lease);
      ShardWork work{&cache->spec, &cache->maps, lease.first_episode(), lease.episode_count(), lease.shard().shard_index()};
      if (cache->spec.kind() == v1::DATAGEN) {
        file = run_datagen_shard(work, slot.ref.job_id());
        log("shard " + key + ": " + std::to_string(file->rows) + " rows from " + std::to_string(file->solved) + "/" +
            std::to_string(lease.episode_count()) + " solved instances");
      } else {
        rows = run_eval_shard(work, [&](const std::string& h) { return model_path(h); }, &slot.abort, options.pause_ms);
      }
    } catch (const std::exception& e) {
      log("shard " + key + " failed: " + e.what());
      fail(slot.ref, e.what(), false);
      release();
      std::lock_guard lock(stats_mutex);
      ++stats.failures;
      return;
    }
    if (slot.lost) {
      log("shard " + key + ": lease lost, result dropped");
      release();
      return;
    }
    if (!file && static_cast<int32_t>(rows.size()) < lease.episode_count()) {  // stopped mid-shard: hand it back
      fail(slot.ref, "worker shutting down", true);
      log("shard " + key + " given back");
      release();
      std::lock_guard lock(stats_mutex);
      ++stats.given_back;
      return;
    }
    // Deliver, retrying transient failures (a coordinator restart) with backoff;
    // a repeat after a lost reply is answered as a duplicate, never stored twice.
    int backoff = 100, tries_while_stopping = 0;
    while (true) {
      v1::CompleteReply reply;
      const auto status = send_completion(slot.ref, rows, file ? &*file : nullptr, reply);
      if (status.ok()) {
        std::lock_guard lock(stats_mutex);
        if (reply.accepted()) {
          ++stats.shards_completed;
          stats.episodes += file ? lease.episode_count() : static_cast<int64_t>(rows.size());
        } else {
          ++stats.duplicates;
        }
        break;
      }
      if (check_fatal(status)) break;
      if (!transient(status)) {
        log("shard " + key + " result refused: " + status.error_message());
        break;
      }
      log("shard " + key + " result not delivered (" + status.error_message() + "), retrying");
      if (stopping) {
        if (++tries_while_stopping > 3) break;  // the lease expires and another worker redoes it
        std::this_thread::sleep_for(std::chrono::milliseconds(backoff));
      } else {
        pause(backoff);
      }
      backoff = std::min(backoff * 2, options.max_backoff_ms);
    }
    release();
  }

  void lease_loop() {
    int backoff = 100;
    std::string last_failure;  // logged once per streak of the same error, not at every retry
    while (!stopping) {
      v1::LeaseRequest request;
      request.set_worker_id(id());
      {
        std::lock_guard lock(jobs_mutex);
        for (const auto& [job_id, cache] : jobs) request.add_known_jobs(job_id);
      }
      v1::LeaseReply reply;
      grpc::ClientContext context;
      proto::prepare_call(context, options.token, std::chrono::milliseconds(options.rpc_timeout_ms));
      const auto status = stub->LeaseShard(&context, request, &reply);
      if (!status.ok()) {
        if (check_fatal(status)) return;
        if (status.error_code() == grpc::StatusCode::NOT_FOUND) {
          register_worker();
          continue;
        }
        // Say why the worker is idle (a coordinator whose disk is full refuses leases too).
        if (status.error_message() != last_failure) {
          last_failure = status.error_message();
          log("lease refused (" + last_failure + "), retrying with backoff from " + std::to_string(backoff) + " ms");
        }
        if (!pause(backoff)) return;
        backoff = std::min(backoff * 2, options.max_backoff_ms);
        continue;
      }
      backoff = 100;
      last_failure.clear();
      if (!reply.has_shard()) {
        if (!pause(std::max(10, reply.retry_after_ms()))) return;
        continue;
      }
      process(reply.lease());
    }
  }
};

Worker::Worker(WorkerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
Worker::~Worker() { stop(); }

int Worker::run() {
  if (!impl_->register_worker()) {
    if (!impl_->fatal.empty()) throw std::runtime_error(impl_->fatal);
    return 0;
  }
  std::thread heartbeat([this] { impl_->heartbeat_loop(); });
  std::vector<std::thread> loops;
  for (int i = 0; i < impl_->options.threads; ++i) loops.emplace_back([this] { impl_->lease_loop(); });
  for (auto& t : loops) t.join();
  impl_->stop();
  heartbeat.join();
  if (!impl_->fatal.empty()) throw std::runtime_error(impl_->fatal);
  return 0;
}

void Worker::stop() { impl_->stop(); }

WorkerStats Worker::stats() const {
  std::lock_guard lock(impl_->stats_mutex);
  return impl_->stats;
}

}  // namespace mapfw::worker
