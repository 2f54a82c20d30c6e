#include "jobs_service.hpp"

#include <thread>

#include "mapfw/core/sha256.hpp"
#include "mapfw/proto/job_spec.hpp"

namespace mapfw::server {
namespace {

grpc::Status not_found(int64_t job_id) { return {grpc::StatusCode::NOT_FOUND, "no job " + std::to_string(job_id)}; }

bool finished(v1::JobState s) { return s == v1::DONE || s == v1::FAILED || s == v1::CANCELLED; }

// WatchJob polls the store: not faster than this (each poll reads the job), not slower
// than a client could mean.
constexpr int kMinWatchIntervalMs = 50, kDefaultWatchIntervalMs = 500, kMaxWatchIntervalMs = 60000;

}  // namespace

class JobsService::WatchSlot {
 public:
  // Takes a place, or leaves `refusal` saying which bound is full.
  WatchSlot(JobsService& s, int64_t job, std::string client) : s_(s), job_(job), client_(std::move(client)) {
    std::lock_guard lock(s_.watch_mutex_);
    const auto& o = s_.state_.options;
    if (s_.watchers_by_job_[job_] >= o.max_watchers_per_job)
      refusal = "job " + std::to_string(job_) + " already has " + std::to_string(o.max_watchers_per_job) +
                " watchers (the coordinator's max_watchers_per_job): poll GetJob, or watch later";
    else if (s_.watchers_by_client_[client_] >= o.max_watchers_per_client)
      refusal = "this connection already watches " + std::to_string(o.max_watchers_per_client) +
                " jobs (the coordinator's max_watchers_per_client)";
    if (!refusal.empty()) return;
    ++s_.watchers_by_job_[job_];
    ++s_.watchers_by_client_[client_];
    held_ = true;
  }
  ~WatchSlot() {
    if (!held_) return;
    std::lock_guard lock(s_.watch_mutex_);
    if (--s_.watchers_by_job_[job_] == 0) s_.watchers_by_job_.erase(job_);
    if (--s_.watchers_by_client_[client_] == 0) s_.watchers_by_client_.erase(client_);
  }
  std::string refusal;

 private:
  JobsService& s_;
  int64_t job_;
  std::string client_;
  bool held_ = false;
};

grpc::Status JobsService::SubmitJob(grpc::ServerContext* context, const v1::SubmitJobRequest* request,
                                    v1::SubmitJobReply* reply) {
  return handle(state_, context, "SubmitJob", [&]() -> grpc::Status {
    const v1::JobSpec spec = proto::with_defaults(request->spec());
    proto::JobMaps maps;
    // One validation at a time: each may hold a job's maps (up to its cell limit) in memory.
    std::lock_guard validating(submit_mutex_);
    try {
      maps = proto::validate_job_spec(spec, state_.options.solver_known);
    } catch (const proto::SpecError& e) {
      return {grpc::StatusCode::INVALID_ARGUMENT, e.what()};
    }
    for (int i = 0; i < spec.solvers_size(); ++i) {
      const auto& hash = spec.solvers(i).model_hash();
      if (!hash.empty() && !state_.store.has_model(hash))
        return {grpc::StatusCode::INVALID_ARGUMENT,
                "solvers[" + std::to_string(i) + "].model_hash: no uploaded model " + hash + " (upload it first)"};
      if (!hash.empty() && state_.options.solver_model_problem) {
        const auto bytes = state_.store.model(hash);
        const std::string problem = bytes ? state_.options.solver_model_problem(spec.solvers(i).name(), *bytes) : "";
        if (!problem.empty())
          return {grpc::StatusCode::INVALID_ARGUMENT, "solvers[" + std::to_string(i) + "] (model " + hash + "): " + problem};
      }
    }
    const int64_t episodes = proto::episode_count(spec, maps.maps.size());
    // Bounded work queued per coordinator: one token holder cannot queue without end.
    const storage::QueueCounts queued = state_.store.queued();
    const int64_t new_shards = (episodes + spec.shard_size() - 1) / spec.shard_size();
    if (queued.jobs + 1 > state_.options.max_queued_jobs)
      return {grpc::StatusCode::RESOURCE_EXHAUSTED,
              std::to_string(queued.jobs) + " jobs are queued or running, the coordinator's limit (max_queued_jobs " +
                  std::to_string(state_.options.max_queued_jobs) + "): wait for some to finish"};
    if (queued.shards + new_shards > state_.options.max_queued_shards)
      return {grpc::StatusCode::RESOURCE_EXHAUSTED,
              "this job's " + std::to_string(new_shards) + " shards and the " + std::to_string(queued.shards) +
                  " unfinished ones are more than the coordinator's limit (max_queued_shards " +
                  std::to_string(state_.options.max_queued_shards) + ")"};
    std::vector<storage::NewShard> shards;
    for (int64_t first = 0; first < episodes; first += spec.shard_size())
      shards.push_back({first, static_cast<int32_t>(std::min<int64_t>(spec.shard_size(), episodes - first))});
    const int64_t id = state_.store.create_job(spec, maps.family, episodes, shards, State::now_ms());
    reply->set_job_id(id);
    reply->set_shards(static_cast<int32_t>(shards.size()));
    reply->set_episodes(episodes);
    return grpc::Status::OK;
  });
}

grpc::Status JobsService::GetJob(grpc::ServerContext* context, const v1::JobRef* request, v1::JobStatus* reply) {
  return handle(state_, context, "GetJob", [&]() -> grpc::Status {
    auto status = state_.store.job_status(request->job_id());
    if (!status) return not_found(request->job_id());
    *reply = std::move(*status);
    return grpc::Status::OK;
  });
}

grpc::Status JobsService::ListJobs(grpc::ServerContext* context, const v1::ListJobsRequest* request,
                                   v1::ListJobsReply* reply) {
  return handle(state_, context, "ListJobs", [&]() -> grpc::Status {
    for (auto& s : state_.store.list_jobs(request->limit())) *reply->add_jobs() = std::move(s);
    return grpc::Status::OK;
  });
}

grpc::Status JobsService::CancelJob(grpc::ServerContext* context, const v1::JobRef* request, v1::JobStatus* reply) {
  return handle(state_, context, "CancelJob", [&]() -> grpc::Status {
    if (!state_.store.cancel_job(request->job_id(), State::now_ms())) return not_found(request->job_id());
    *reply = *state_.store.job_status(request->job_id());
    return grpc::Status::OK;
  });
}

grpc::Status JobsService::WatchJob(grpc::ServerContext* context, const v1::WatchJobRequest* request,
                                   grpc::ServerWriter<v1::JobStatus>* writer) {
  return handle(state_, context, "WatchJob", [&]() -> grpc::Status {
    if (request->interval_ms() < 0 || request->interval_ms() > kMaxWatchIntervalMs)
      return {grpc::StatusCode::INVALID_ARGUMENT, "interval_ms: must be in [0, " + std::to_string(kMaxWatchIntervalMs) +
                                                      "] (0: " + std::to_string(kDefaultWatchIntervalMs) + ")"};
    const auto interval = std::chrono::milliseconds(
        request->interval_ms() > 0 ? std::max(request->interval_ms(), kMinWatchIntervalMs) : kDefaultWatchIntervalMs);
    const WatchSlot slot(*this, request->job_id(), context->peer());
    if (!slot.refusal.empty()) return {grpc::StatusCode::RESOURCE_EXHAUSTED, slot.refusal};
    std::string last;
    while (!context->IsCancelled() && !state_.stopping) {
      auto status = state_.store.job_status(request->job_id());
      if (!status) return not_found(request->job_id());
      // Only changes are sent (the rate field moves every time, so compare the rest).
      v1::JobStatus key = *status;
      key.clear_episodes_per_second();
      std::string serialized = key.SerializeAsString();
      if (serialized != last) {
        if (!writer->Write(*status)) break;
        last = std::move(serialized);
      }
      if (finished(status->state())) break;
      if (!state_.sleep_for(interval, [&] { return context->IsCancelled(); })) break;
    }
    return grpc::Status::OK;
  });
}

grpc::Status JobsService::QueryResults(grpc::ServerContext* context, const v1::QueryResultsRequest* request,
                                       grpc::ServerWriter<v1::RowBatch>* writer) {
  return handle(state_, context, "QueryResults", [&]() -> grpc::Status {
    if (!state_.store.job_status(request->job_id())) return not_found(request->job_id());
    const int batch = request->batch_size() > 0 ? std::min(request->batch_size(), 10000) : 1000;
    int64_t after = -1;
    while (!context->IsCancelled()) {
      auto rows = state_.store.rows_after(request->job_id(), after, batch);
      if (rows.empty()) break;
      after = rows.back().episode_index();
      v1::RowBatch message;
      for (auto& r : rows) *message.add_rows() = std::move(r);
      if (!writer->Write(message)) break;
    }
    return grpc::Status::OK;
  });
}

grpc::Status JobsService::UploadModel(grpc::ServerContext* context, grpc::ServerReader<v1::ModelChunk>* reader,
                                      v1::UploadModelReply* reply) {
  return handle(state_, context, "UploadModel", [&]() -> grpc::Status {
    // At most max_concurrent_uploads at once; the others wait for a turn (or their deadline).
    {
      std::unique_lock lock(upload_mutex_);
      while (uploads_ >= state_.options.max_concurrent_uploads) {
        if (context->IsCancelled() || state_.stopping)
          return {grpc::StatusCode::CANCELLED, "cancelled while waiting for an upload slot"};
        upload_cv_.wait_for(lock, std::chrono::milliseconds(100));
      }
      ++uploads_;
    }
    struct Turn {
      JobsService& s;
      ~Turn() {
        {
          std::lock_guard lock(s.upload_mutex_);
          --s.uploads_;
        }
        s.upload_cv_.notify_one();
      }
    } turn{*this};
    // Streamed to a temporary file beside the stored models and hashed as it comes: memory holds
    // one chunk, not the model (three 300 MB uploads once peaked at 1.7 GB with each whole in
    // memory, then at 620 MB while each was copied into SQLite). Every way out but the last
    // line removes the file.
    storage::ModelUpload upload(state_.store.models_dir());
    std::string claimed;
    v1::ModelChunk chunk;
    while (reader->Read(&chunk)) {
      if (static_cast<int64_t>(chunk.data().size()) > state_.options.max_model_bytes - upload.size())
        return {grpc::StatusCode::RESOURCE_EXHAUSTED, "model larger than the coordinator accepts (max_model_bytes " +
                                                          std::to_string(state_.options.max_model_bytes) + ")"};
      upload.add(chunk.data());
      if (!chunk.sha256().empty()) claimed = chunk.sha256();
    }
    if (context->IsCancelled()) return {grpc::StatusCode::CANCELLED, "the upload was cancelled"};
    const int64_t size = upload.size();
    if (size == 0) return {grpc::StatusCode::INVALID_ARGUMENT, "data: empty model upload"};
    const std::string digest = upload.sha256();
    if (!claimed.empty() && claimed != digest)
      return {grpc::StatusCode::DATA_LOSS, "sha256: upload hashes to " + digest + ", the client said " + claimed};
    reply->set_already_present(state_.store.has_model(digest));
    if (!reply->already_present()) state_.store.add_model(upload, State::now_ms());
    reply->set_sha256(digest);
    reply->set_size(size);
    return grpc::Status::OK;
  });
}

}  // namespace mapfw::server
