#pragma once
#include <memory>
#include <mutex>
#include <unordered_map>

#include "mapfw/v1/service.grpc.pb.h"
#include "state.hpp"

namespace mapfw::server {

// The worker-facing service: register, lease, heartbeat, complete (streamed), fail, fetch models.
class WorkService final : public v1::Work::Service {
 public:
  explicit WorkService(State& state) : state_(state) {}
  grpc::Status Register(grpc::ServerContext*, const v1::RegisterRequest*, v1::RegisterReply*) override;
  grpc::Status LeaseShard(grpc::ServerContext*, const v1::LeaseRequest*, v1::LeaseReply*) override;
  grpc::Status Heartbeat(grpc::ServerContext*, const v1::HeartbeatRequest*, v1::HeartbeatReply*) override;
  grpc::Status CompleteShard(grpc::ServerContext*, grpc::ServerReader<v1::CompleteChunk>*, v1::CompleteReply*) override;
  grpc::Status FailShard(grpc::ServerContext*, const v1::FailRequest*, v1::FailReply*) override;
  grpc::Status FetchModel(grpc::ServerContext*, const v1::FetchModelRequest*, grpc::ServerWriter<v1::ModelChunk>*) override;

 private:
  // Specs are immutable once stored, so they are cached per job (up to a byte bound).
  std::shared_ptr<const v1::JobSpec> job_spec(int64_t job_id);
  // touch_worker for LeaseShard, written to the store at most once per
  // heartbeat interval per worker: a lease is not a heartbeat (Heartbeat
  // always writes), and a fast worker leases hundreds of times a second.
  // Workers are never deleted, so one seen by this process stays known.
  bool touch_worker_on_lease(int64_t worker_id, int64_t now_ms);

  State& state_;
  std::mutex specs_mutex_;
  std::unordered_map<int64_t, std::shared_ptr<const v1::JobSpec>> specs_;
  size_t spec_bytes_ = 0;
  std::mutex touched_mutex_;
  std::unordered_map<int64_t, int64_t> touched_ms_;  // worker -> last time its heartbeat was written here
};

}  // namespace mapfw::server
