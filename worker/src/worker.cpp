#include "mapfw/worker/worker.hpp"

#include <unistd.h>

#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "mapfw/worker/backoff.hpp"
#include "mapfw/worker/job_cache.hpp"
#include "mapfw/worker/lease_set.hpp"
#include "mapfw/core/sha256.hpp"
#include "mapfw/proto/job_spec.hpp"
#include "mapfw/proto/security.hpp"
#include "mapfw/v1/service.grpc.pb.h"
#include "mapfw/worker/datagen_runner.hpp"
#include "mapfw/worker/shard_runner.hpp"
#include "mapfw/worker/model_cache.hpp"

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

WorkerOptions with_defaults(WorkerOptions o) {
  if (o.name.empty()) o.name = default_name();
  if (o.cache_dir.empty()) o.cache_dir = (std::filesystem::temp_directory_path() / "mapfw-worker-cache").string();
  o.threads = std::max(1, o.threads);
  return o;
}

// What running one shard gave: the rows of an eval shard, or the file of a datagen shard.
struct ShardResult {
  std::vector<v1::EpisodeRow> rows;
  std::optional<DatagenOutput> file;
};

}  // namespace

// The worker's threads: `threads` lease loops (lease, run, deliver) and one heartbeat loop.
// The state they share lives in its own classes (the leases held, the jobs and the models
// known); what is here is the protocol with the coordinator.
struct Worker::Impl {
  explicit Impl(WorkerOptions o)
      : options(with_defaults(std::move(o))),
        stub(v1::Work::NewStub(proto::make_channel(options.coordinator, options.tls))),
        models(*stub, options) {}

  WorkerOptions options;
  std::unique_ptr<v1::Work::Stub> stub;
  LeaseSet leases;
  JobCache jobs;
  ModelCache models;

  std::atomic<bool> stopping{false};
  std::mutex wait_mutex;  // with `wake`: pause() sleeps until its time or stop()
  std::condition_variable wake;
  std::string fatal;      // set once, under wait_mutex; ends run()

  std::mutex id_mutex;    // the registration: re-registering after a coordinator restart changes both
  int64_t worker_id = 0;
  int heartbeat_ms = 1000;

  mutable std::mutex stats_mutex;
  WorkerStats stats;

  void log(const std::string& line) {
    if (options.log) options.log(line);
  }

  void count(int64_t WorkerStats::*field, int64_t n = 1) {
    std::lock_guard lock(stats_mutex);
    stats.*field += n;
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
    leases.abort_all();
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
    Backoff backoff(options.max_backoff_ms);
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
      const int wait = backoff.next();
      log("coordinator unreachable (" + status.error_message() + "), retrying in " + std::to_string(wait) + " ms");
      if (!pause(wait)) return false;
    }
    return false;
  }

  void heartbeat_loop() {
    while (pause(heartbeat_ms)) {
      v1::HeartbeatRequest request;
      request.set_worker_id(id());
      for (const auto& ref : leases.refs()) *request.add_held() = ref;
      v1::HeartbeatReply reply;
      grpc::ClientContext context;
      proto::prepare_call(context, options.token, std::chrono::milliseconds(options.rpc_timeout_ms));
      const auto status = stub->Heartbeat(&context, request, &reply);
      if (!status.ok()) {
        if (check_fatal(status)) return;
        if (status.error_code() == grpc::StatusCode::NOT_FOUND) register_worker();
        continue;  // transient: the next beat tries again
      }
      leases.mark_lost(reply.lost());
    }
  }

  grpc::Status send_completion(const v1::ShardRef& ref, const ShardResult& result, v1::CompleteReply& reply) {
    const std::vector<v1::EpisodeRow>& rows = result.rows;
    const DatagenOutput* file = result.file ? &*result.file : nullptr;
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

  // The shard's episodes (eval) or its file (datagen); throws on a bad job or a failed run.
  ShardResult run_shard(const v1::ShardLease& lease, const LeaseSet::Lease& held) {
    const auto job = jobs.of(lease);
    ShardWork work{&job->spec, &job->maps, lease.first_episode(), lease.episode_count(), lease.shard().shard_index()};
    ShardResult result;
    if (job->spec.kind() == v1::DATAGEN) {
      result.file = run_datagen_shard(work, held.ref().job_id());
      log("shard " + held.key() + ": " + std::to_string(result.file->rows) + " rows from " +
          std::to_string(result.file->solved) + "/" + std::to_string(lease.episode_count()) + " solved instances");
    } else {
      result.rows = run_eval_shard(work, [&](const std::string& h) { return models.path(h); }, held.abort_flag(),
                                   options.pause_ms);
    }
    return result;
  }

  // Delivers a result, retrying transient failures (a coordinator restart) with backoff; a
  // repeat after a lost reply is answered as a duplicate, never stored twice.
  void deliver(const LeaseSet::Lease& held, const ShardResult& result, int64_t episodes) {
    Backoff backoff(options.max_backoff_ms);
    int tries_while_stopping = 0;
    while (true) {
      v1::CompleteReply reply;
      const auto status = send_completion(held.ref(), result, reply);
      if (status.ok()) {
        if (reply.accepted()) {
          std::lock_guard lock(stats_mutex);
          ++stats.shards_completed;
          stats.episodes += episodes;
        } else {
          count(&WorkerStats::duplicates);
        }
        return;
      }
      if (check_fatal(status)) return;
      if (!transient(status)) {
        log("shard " + held.key() + " result refused: " + status.error_message());
        return;
      }
      log("shard " + held.key() + " result not delivered (" + status.error_message() + "), retrying");
      if (stopping) {
        if (++tries_while_stopping > 3) return;  // the lease expires and another worker redoes it
        std::this_thread::sleep_for(std::chrono::milliseconds(backoff.next()));
      } else {
        pause(backoff.next());
      }
    }
  }

  void process(const v1::ShardLease& lease) {
    const LeaseSet::Lease held(leases, lease.shard());  // in the heartbeats until this returns
    ShardResult result;
    try {
      result = run_shard(lease, held);
    } catch (const std::exception& e) {
      log("shard " + held.key() + " failed: " + e.what());
      fail(held.ref(), e.what(), false);
      count(&WorkerStats::failures);
      return;
    }
    if (held.lost()) {
      log("shard " + held.key() + ": lease lost, result dropped");
      return;
    }
    if (!result.file && static_cast<int32_t>(result.rows.size()) < lease.episode_count()) {  // stopped mid-shard
      fail(held.ref(), "worker shutting down", true);
      log("shard " + held.key() + " given back");
      count(&WorkerStats::given_back);
      return;
    }
    deliver(held, result, result.file ? lease.episode_count() : static_cast<int64_t>(result.rows.size()));
  }

  void lease_loop() {
    Backoff backoff(options.max_backoff_ms);
    std::string last_failure;  // logged once per streak of the same error, not at every retry
    while (!stopping) {
      v1::LeaseRequest request;
      request.set_worker_id(id());
      for (int64_t job_id : jobs.known()) request.add_known_jobs(job_id);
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
          log("lease refused (" + last_failure + "), retrying with backoff from " + std::to_string(backoff.peek()) + " ms");
        }
        if (!pause(backoff.next())) return;
        continue;
      }
      backoff.reset();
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
