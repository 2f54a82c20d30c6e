#include "work_service.hpp"

#include <algorithm>
#include <fstream>

#include "mapfw/core/sha256.hpp"
#include "mapfw/proto/job_spec.hpp"

namespace mapfw::server {
namespace {

constexpr int kIdleRetryMs = 250;
constexpr size_t kModelChunkBytes = 1 << 20;
constexpr int kMaxHeldPerHeartbeat = 1024;      // leases one heartbeat may renew
constexpr size_t kMaxCachedSpecBytes = 256 << 20;  // specs kept in memory for LeaseShard

grpc::Status unknown_worker(int64_t id) {
  return {grpc::StatusCode::NOT_FOUND, "unknown worker " + std::to_string(id) + ": register first"};
}

grpc::Status invalid(const std::string& message) { return {grpc::StatusCode::INVALID_ARGUMENT, message}; }

// A row's values must be ones a worker running `spec` can produce for that episode.
std::string row_error(const v1::JobSpec& spec, const v1::EpisodeRow& r, size_t i) {
  const std::string at = "rows[" + std::to_string(i) + "].";
  const auto in01 = [](double v) { return v >= 0 && v <= 1; };  // false for NaN
  const auto text_ok = [](const std::string& t) { return t.size() <= proto::kMaxNameTextBytes; };
  if (!in01(r.csr())) return at + "csr: " + std::to_string(r.csr()) + " is not in [0, 1]";
  if (!in01(r.isr())) return at + "isr: " + std::to_string(r.isr()) + " is not in [0, 1]";
  if (r.soc() < 0) return at + "soc: negative";
  if (r.makespan() < 0 || r.makespan() > spec.horizon()) return at + "makespan: not in [0, horizon]";
  if (r.steps() < 0 || r.steps() > spec.horizon()) return at + "steps: not in [0, horizon]";
  if (!(r.wall_ms() >= 0 && r.wall_ms() < 1e12)) return at + "wall_ms: not a time";
  if (!text_ok(r.solver()) || !text_ok(r.model_hash()) || !text_ok(r.family()) || !text_ok(r.map_name()) ||
      !text_ok(r.map_hash()))
    return at + "a text field is longer than " + std::to_string(proto::kMaxNameTextBytes) + " bytes";
  const auto key = proto::episode_key(spec, r.episode_index());
  if (r.agents() != key.agents) return at + "agents: episode " + std::to_string(r.episode_index()) + " has " +
                                        std::to_string(key.agents) + " agents, not " + std::to_string(r.agents());
  if (r.seed() != key.seed) return at + "seed: not the episode's seed";
  // The solver name is not compared: rows carry the canonical name ("slow:2" is stored as "mapfw-slow2").
  return "";
}

}  // namespace

std::shared_ptr<const v1::JobSpec> WorkService::job_spec(int64_t job_id) {
  std::lock_guard lock(specs_mutex_);
  if (auto it = specs_.find(job_id); it != specs_.end()) return it->second;
  auto spec = state_.store.job_spec(job_id);
  if (!spec) return nullptr;
  // Bounded: specs of old jobs are dropped (and read again if ever needed).
  const size_t bytes = spec->ByteSizeLong();
  if (spec_bytes_ + bytes > kMaxCachedSpecBytes) {
    specs_.clear();
    spec_bytes_ = 0;
  }
  spec_bytes_ += bytes;
  auto shared = std::make_shared<const v1::JobSpec>(std::move(*spec));
  specs_[job_id] = shared;
  return shared;
}

bool WorkService::touch_worker_on_lease(int64_t worker_id, int64_t now_ms) {
  {
    std::lock_guard lock(touched_mutex_);
    const auto it = touched_ms_.find(worker_id);
    if (it != touched_ms_.end() && now_ms - it->second < state_.options.heartbeat_ms) return true;
  }
  if (!state_.store.touch_worker(worker_id, now_ms)) return false;
  std::lock_guard lock(touched_mutex_);
  touched_ms_[worker_id] = now_ms;
  return true;
}

grpc::Status WorkService::Register(grpc::ServerContext* context, const v1::RegisterRequest* request,
                                   v1::RegisterReply* reply) {
  return handle(state_, context, "Register", [&]() -> grpc::Status {
    if (request->protocol_version() != proto::kProtocolVersion)
      return {grpc::StatusCode::FAILED_PRECONDITION,
              "protocol_version: worker speaks " + std::to_string(request->protocol_version()) + ", coordinator " +
                  std::to_string(proto::kProtocolVersion)};
    if (request->name().size() > proto::kMaxNameTextBytes)
      return invalid("name: longer than " + std::to_string(proto::kMaxNameTextBytes) + " bytes");
    const int64_t now = State::now_ms();
    int64_t id = request->worker_id();
    if (id == 0 || !state_.store.touch_worker(id, now))
      id = state_.store.register_worker(request->name(), std::max(1, request->threads()), now);
    reply->set_worker_id(id);
    reply->set_heartbeat_interval_ms(state_.options.heartbeat_ms);
    reply->set_lease_ms(state_.options.lease_ms);
    return grpc::Status::OK;
  });
}

grpc::Status WorkService::LeaseShard(grpc::ServerContext* context, const v1::LeaseRequest* request,
                                     v1::LeaseReply* reply) {
  return handle(state_, context, "LeaseShard", [&]() -> grpc::Status {
    const int64_t now = State::now_ms();
    if (!touch_worker_on_lease(request->worker_id(), now)) return unknown_worker(request->worker_id());
    if (state_.draining || state_.stopping) {
      reply->set_retry_after_ms(kIdleRetryMs);
      return grpc::Status::OK;
    }
    auto lease = state_.store.lease_next(request->worker_id(), now, state_.options.lease_ms);
    if (!lease) {
      reply->set_retry_after_ms(kIdleRetryMs);
      return grpc::Status::OK;
    }
    reply->set_has_shard(true);
    auto* out = reply->mutable_lease();
    *out->mutable_shard() = lease->ref;
    out->set_first_episode(lease->first_episode);
    out->set_episode_count(lease->episode_count);
    out->set_lease_expires_ms(lease->expires_ms);
    const auto& known = request->known_jobs();
    if (std::find(known.begin(), known.end(), lease->ref.job_id()) == known.end()) {
      const auto spec = job_spec(lease->ref.job_id());
      if (!spec) return {grpc::StatusCode::INTERNAL, "leased a shard of a job without a spec"};
      *out->mutable_spec() = *spec;
    }
    return grpc::Status::OK;
  });
}

grpc::Status WorkService::Heartbeat(grpc::ServerContext* context, const v1::HeartbeatRequest* request,
                                    v1::HeartbeatReply* reply) {
  return handle(state_, context, "Heartbeat", [&]() -> grpc::Status {
    if (request->held_size() > kMaxHeldPerHeartbeat)
      return invalid("held: more than " + std::to_string(kMaxHeldPerHeartbeat) + " leases in one heartbeat");
    const int64_t now = State::now_ms();
    if (!state_.store.touch_worker(request->worker_id(), now)) return unknown_worker(request->worker_id());
    for (const auto& ref : request->held())
      if (!state_.store.extend_lease(ref, request->worker_id(), now, state_.options.lease_ms)) *reply->add_lost() = ref;
    return grpc::Status::OK;
  });
}

grpc::Status WorkService::CompleteShard(grpc::ServerContext* context, grpc::ServerReader<v1::CompleteChunk>* reader,
                                        v1::CompleteReply* reply) {
  return handle(state_, context, "CompleteShard", [&]() -> grpc::Status {
    v1::CompleteChunk chunk;
    if (!reader->Read(&chunk) || !chunk.has_header())
      return {grpc::StatusCode::INVALID_ARGUMENT, "header: a completion stream starts with its header"};
    const v1::CompleteHeader header = chunk.header();
    // Decided from the header, before the rows and bytes arrive: who may complete this
    // attempt, and how much it can carry (an eval shard one row per episode and no file,
    // a datagen shard a file and no rows).
    const auto check = state_.store.check_completion(header.shard(), header.worker_id());
    if (check.outcome == storage::CompleteOutcome::Rejected) {
      state_.metrics.completion("rejected");
      return {grpc::StatusCode::FAILED_PRECONDITION, check.message};
    }
    if (check.outcome == storage::CompleteOutcome::Duplicate) {
      state_.metrics.completion("duplicate");
      state_.metrics.count_persistent("duplicate_completions");
      reply->set_duplicate(true);
      reply->set_message(check.message);
      return grpc::Status::OK;
    }
    const auto spec = job_spec(header.shard().job_id());
    if (!spec) return {grpc::StatusCode::INTERNAL, "a shard of a job without a spec"};
    const bool eval = check.kind == v1::EVAL;
    if (eval && !header.file_name().empty()) return invalid("file_name: an eval shard has no file");
    if (!eval && header.file_name().empty()) return invalid("file_name: a datagen shard needs its shard file");
    if (header.file_name().size() > proto::kMaxNameTextBytes) return invalid("file_name: too long");
    const size_t max_rows = eval ? static_cast<size_t>(check.episode_count) : 0;
    std::vector<v1::EpisodeRow> rows;
    std::string file;
    bool have_trailer = false;
    v1::CompleteTrailer trailer;
    while (reader->Read(&chunk)) {
      if (have_trailer) return {grpc::StatusCode::INVALID_ARGUMENT, "trailer: data after the trailer"};
      switch (chunk.part_case()) {
        case v1::CompleteChunk::kRows:
          if (static_cast<size_t>(chunk.rows().rows_size()) > max_rows - rows.size()) {
            state_.metrics.completion("rejected");
            return invalid("rows: more than the shard's " + std::to_string(max_rows) + " rows");
          }
          for (const auto& r : chunk.rows().rows()) {
            if (r.episode_index() < check.first_episode || r.episode_index() >= check.first_episode + check.episode_count)
              return invalid("rows[" + std::to_string(rows.size()) + "].episode_index: outside the shard");
            if (const std::string error = row_error(*spec, r, rows.size()); !error.empty()) {
              state_.metrics.completion("rejected");
              return invalid(error);
            }
            rows.push_back(r);
          }
          break;
        case v1::CompleteChunk::kFile:
          if (eval) return invalid("file: an eval shard has no file");
          if (chunk.file().offset() != static_cast<int64_t>(file.size()))
            return {grpc::StatusCode::INVALID_ARGUMENT, "file.offset: chunks out of order"};
          if (static_cast<int64_t>(file.size() + chunk.file().data().size()) > state_.options.max_shard_file_bytes)
            return {grpc::StatusCode::RESOURCE_EXHAUSTED, "file: shard file larger than the coordinator accepts"};
          file += chunk.file().data();
          break;
        case v1::CompleteChunk::kTrailer:
          trailer = chunk.trailer();
          have_trailer = true;
          break;
        default:
          return {grpc::StatusCode::INVALID_ARGUMENT, "part: unexpected message in a completion stream"};
      }
    }
    // A stream cut short (worker died, network broke) stores nothing; the
    // worker retries or its lease expires and the shard runs again.
    if (!have_trailer) {
      state_.metrics.completion("truncated");
      return {grpc::StatusCode::DATA_LOSS, "trailer: the completion stream ended before its trailer"};
    }
    if (trailer.row_count() != static_cast<int64_t>(rows.size()) || trailer.file_size() != static_cast<int64_t>(file.size())) {
      state_.metrics.completion("truncated");
      return {grpc::StatusCode::DATA_LOSS, "trailer: " + std::to_string(rows.size()) + " rows and " +
                                               std::to_string(file.size()) + " file bytes arrived, the trailer says " +
                                               std::to_string(trailer.row_count()) + " and " +
                                               std::to_string(trailer.file_size())};
    }
    std::optional<storage::ShardFile> shard_file;
    if (!header.file_name().empty()) {
      const std::string hash = sha256_hex(file);
      if (hash != trailer.file_sha256()) {
        state_.metrics.completion("truncated");
        return {grpc::StatusCode::DATA_LOSS, "trailer.file_sha256: the file arrived with hash " + hash};
      }
      shard_file = storage::ShardFile{header.file_name(), std::move(file), hash};
    }
    const auto result = state_.store.complete_shard(header.shard(), header.worker_id(), rows, shard_file, State::now_ms());
    reply->set_message(result.message);
    switch (result.outcome) {
      case storage::CompleteOutcome::Accepted:
        reply->set_accepted(true);
        state_.metrics.completion("accepted");
        state_.metrics.episodes_stored(static_cast<int64_t>(rows.size()));
        return grpc::Status::OK;
      case storage::CompleteOutcome::Duplicate:
        reply->set_duplicate(true);
        state_.metrics.completion("duplicate");
        return grpc::Status::OK;
      case storage::CompleteOutcome::Rejected:
        state_.metrics.completion("rejected");
        return {grpc::StatusCode::FAILED_PRECONDITION, result.message};
    }
    return grpc::Status::OK;
  });
}

grpc::Status WorkService::FailShard(grpc::ServerContext* context, const v1::FailRequest* request, v1::FailReply* reply) {
  return handle(state_, context, "FailShard", [&]() -> grpc::Status {
    if (request->error().size() > proto::kMaxErrorTextBytes)
      return invalid("error: longer than " + std::to_string(proto::kMaxErrorTextBytes) + " bytes");
    reply->set_recorded(state_.store.fail_shard(request->shard(), request->worker_id(), request->error(),
                                                request->give_back(), State::now_ms()));
    return grpc::Status::OK;
  });
}

grpc::Status WorkService::FetchModel(grpc::ServerContext* context, const v1::FetchModelRequest* request,
                                     grpc::ServerWriter<v1::ModelChunk>* writer) {
  return handle(state_, context, "FetchModel", [&]() -> grpc::Status {
    const auto stored = state_.store.model_file(request->sha256());
    if (!stored) return {grpc::StatusCode::NOT_FOUND, "no model " + request->sha256()};
    // From the file a chunk at a time: a fetch holds one chunk, whatever the model's size.
    std::ifstream in(stored->path, std::ios::binary);
    if (!in) return {grpc::StatusCode::DATA_LOSS, "model " + request->sha256() + ": cannot open " + stored->path};
    std::string buffer(kModelChunkBytes, '\0');
    for (int64_t sent = 0; sent < stored->size;) {
      const auto n = static_cast<std::streamsize>(std::min<int64_t>(static_cast<int64_t>(buffer.size()), stored->size - sent));
      if (!in.read(buffer.data(), n))
        return {grpc::StatusCode::DATA_LOSS, "model " + request->sha256() + ": " + stored->path + " is shorter than the " +
                                                 std::to_string(stored->size) + " bytes uploaded"};
      sent += n;
      v1::ModelChunk chunk;
      chunk.set_data(buffer.data(), static_cast<size_t>(n));
      if (sent == stored->size) chunk.set_sha256(request->sha256());
      if (!writer->Write(chunk)) break;
    }
    return grpc::Status::OK;
  });
}

}  // namespace mapfw::server
