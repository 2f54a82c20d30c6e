// A worker against a hostile coordinator (a fake Work service in this process):
// a lease outside its job, a model hash that is a path, an invalid spec. The
// worker must refuse each (FailShard naming what is wrong) before running or
// fetching anything.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <thread>

#include <grpcpp/grpcpp.h>

#include "mapfw/proto/job_spec.hpp"
#include "mapfw/v1/service.grpc.pb.h"
#include "mapfw/worker/worker.hpp"
#include "eventually.hpp"
#include "process.hpp"
#include "service_test_util.hpp"

namespace {

namespace v1 = mapfw::v1;

class HostileCoordinator final : public v1::Work::Service {
 public:
  HostileCoordinator(v1::JobSpec spec, int64_t first, int32_t count) : spec_(std::move(spec)), first_(first), count_(count) {}

  grpc::Status Register(grpc::ServerContext*, const v1::RegisterRequest*, v1::RegisterReply* reply) override {
    reply->set_worker_id(1);
    reply->set_heartbeat_interval_ms(100);
    reply->set_lease_ms(600);
    return grpc::Status::OK;
  }
  grpc::Status LeaseShard(grpc::ServerContext*, const v1::LeaseRequest*, v1::LeaseReply* reply) override {
    if (leased_.exchange(true)) {
      reply->set_retry_after_ms(50);
      return grpc::Status::OK;
    }
    reply->set_has_shard(true);
    auto* l = reply->mutable_lease();
    l->mutable_shard()->set_job_id(1);
    l->mutable_shard()->set_attempt(1);
    l->set_first_episode(first_);
    l->set_episode_count(count_);
    *l->mutable_spec() = spec_;
    return grpc::Status::OK;
  }
  grpc::Status Heartbeat(grpc::ServerContext*, const v1::HeartbeatRequest*, v1::HeartbeatReply*) override {
    return grpc::Status::OK;
  }
  grpc::Status CompleteShard(grpc::ServerContext*, grpc::ServerReader<v1::CompleteChunk>* reader, v1::CompleteReply* reply) override {
    v1::CompleteChunk chunk;
    while (reader->Read(&chunk)) {
    }
    completed_ = true;
    reply->set_accepted(true);
    return grpc::Status::OK;
  }
  grpc::Status FailShard(grpc::ServerContext*, const v1::FailRequest* request, v1::FailReply* reply) override {
    std::lock_guard lock(mutex_);
    error_ = request->error();
    failed_ = true;
    reply->set_recorded(true);
    return grpc::Status::OK;
  }
  grpc::Status FetchModel(grpc::ServerContext*, const v1::FetchModelRequest* request,
                          grpc::ServerWriter<v1::ModelChunk>* writer) override {
    {
      std::lock_guard lock(mutex_);
      fetched_.push_back(request->sha256());
    }
    if (model_bytes_ == 0) return {grpc::StatusCode::NOT_FOUND, "no such model"};
    // A model without end (until the worker hangs up, or model_bytes_).
    v1::ModelChunk chunk;
    chunk.set_data(std::string(1 << 20, 'm'));
    for (int64_t sent = 0; sent < model_bytes_; sent += static_cast<int64_t>(chunk.data().size())) {
      if (!writer->Write(chunk)) break;
      model_sent_ = sent + static_cast<int64_t>(chunk.data().size());
    }
    return grpc::Status::OK;
  }
  int64_t model_bytes_ = 0;  // FetchModel: 0 answers NOT_FOUND, else streams this many bytes
  std::atomic<int64_t> model_sent_{0};

  std::string error() {
    std::lock_guard lock(mutex_);
    return error_;
  }
  std::vector<std::string> fetched() {
    std::lock_guard lock(mutex_);
    return fetched_;
  }
  std::atomic<bool> failed_{false}, completed_{false};

 private:
  v1::JobSpec spec_;
  int64_t first_;
  int32_t count_;
  std::atomic<bool> leased_{false};
  std::mutex mutex_;
  std::string error_;
  std::vector<std::string> fetched_;
};

// Serves `fake`, runs one worker against it until it reports the shard failed (or completed).
void run_worker_against(HostileCoordinator& fake, const std::string& name, int64_t max_model_bytes = int64_t{1} << 30) {
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&fake);
  auto server = builder.BuildAndStart();
  ASSERT_TRUE(server && port > 0);
  mapfw::worker::WorkerOptions o;
  o.coordinator = "127.0.0.1:" + std::to_string(port);
  o.token = "t";
  o.cache_dir = mapfw::test::scratch_dir(name).string();
  o.max_model_bytes = max_model_bytes;
  mapfw::worker::Worker worker(o);
  std::thread t([&] { worker.run(); });
  mapfw::test::eventually([&] { return fake.failed_ || fake.completed_; });
  worker.stop();
  t.join();
  server->Shutdown();
}

v1::JobSpec two_episode_job() {
  return mapfw::proto::with_defaults(mapfw::test::generated_job("random", 1, {2}, 2, {"greedy"}, 2));
}

TEST(HostileCoordinator, LeaseOutsideTheJobIsRefused) {
  HostileCoordinator fake(two_episode_job(), 0, 1000);  // the job has 2 episodes
  run_worker_against(fake, "distrust-range");
  EXPECT_TRUE(fake.failed_);
  EXPECT_FALSE(fake.completed_);
  EXPECT_NE(fake.error().find("lease"), std::string::npos) << fake.error();
}

TEST(HostileCoordinator, ModelHashThatIsAPathIsNeverFetchedOrOpened) {
  auto spec = two_episode_job();
  spec.mutable_solvers(0)->set_model_hash("../../../../tmp/not-a-model");
  HostileCoordinator fake(spec, 0, 2);
  run_worker_against(fake, "distrust-hash");
  EXPECT_TRUE(fake.failed_);
  EXPECT_TRUE(fake.fetched().empty()) << "fetched " << fake.fetched().front();
  EXPECT_NE(fake.error().find("model_hash"), std::string::npos) << fake.error();
}

TEST(HostileCoordinator, AModelLargerThanTheWorkerFetchesIsCutOffAndNotKept) {
  // A coordinator that streams a model without end must not fill the worker's disk.
  auto spec = two_episode_job();
  spec.mutable_solvers(0)->set_name("mapfw-fast");
  spec.mutable_solvers(0)->set_model_hash(std::string(64, 'a'));
  HostileCoordinator fake(spec, 0, 2);
  fake.model_bytes_ = int64_t{256} << 20;
  run_worker_against(fake, "distrust-model-size", int64_t{4} << 20);
  EXPECT_TRUE(fake.failed_);
  EXPECT_FALSE(fake.completed_);
  EXPECT_NE(fake.error().find("larger than the 4194304 bytes this worker fetches"), std::string::npos) << fake.error();
  EXPECT_LT(fake.model_sent_.load(), int64_t{64} << 20) << "the worker read on past its bound";
  // Nothing of it is left in the cache.
  const auto models = std::filesystem::path(MAPFW_BINARY_DIR) / "test-scratch" / "distrust-model-size" / "models";
  int64_t kept = 0;
  if (std::filesystem::exists(models))
    for (const auto& e : std::filesystem::recursive_directory_iterator(models))
      if (e.is_regular_file()) kept += static_cast<int64_t>(e.file_size());
  EXPECT_EQ(kept, 0);
}

TEST(HostileCoordinator, InvalidSpecIsRefusedBeforeItRuns) {
  auto spec = two_episode_job();
  spec.set_time_limit_s(1e300);  // multiplied into an int budget, it never ends
  HostileCoordinator fake(spec, 0, 2);
  run_worker_against(fake, "distrust-spec");
  EXPECT_TRUE(fake.failed_);
  EXPECT_FALSE(fake.completed_);
  EXPECT_NE(fake.error().find("time_limit_s"), std::string::npos) << fake.error();
}

}  // namespace
