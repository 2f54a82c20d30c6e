// The coordinator over real loopback gRPC, in this process: authentication,
// spec validation, the worker protocol (duplicates, truncated streams),
// expiry by the reaper, cancel, models by hash, metrics scraped over HTTP,
// and in-process workers whose results equal the in-process run.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "mapfw/client/client.hpp"
#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/core/sha256.hpp"
#include "mapfw/proto/job_spec.hpp"
#include "mapfw/server/server.hpp"
#include "mapfw/v1/service.grpc.pb.h"
#include "mapfw/worker/shard_runner.hpp"
#include "mapfw/worker/worker.hpp"
#include "eventually.hpp"
#include "process.hpp"
#include "service_test_util.hpp"

namespace {

namespace v1 = mapfw::v1;
using namespace std::chrono_literals;

const std::string kToken = "rpc-test-token";

class Coordinator : public mapfw::test::LoopbackCoordinatorTest {
 protected:
  void SetUp() override {
    start(kToken, [](mapfw::server::ServerOptions& o) {
      o.lease_ms = 600;
      o.heartbeat_ms = 100;
    });
  }
  mapfw::client::Client client() { return mapfw::client::Client({address_, kToken, {}, 10000}); }

  int64_t register_worker() {
    grpc::ClientContext c;
    call(c);
    v1::RegisterRequest req;
    req.set_name("sim");
    req.set_protocol_version(mapfw::proto::kProtocolVersion);
    v1::RegisterReply reply;
    EXPECT_TRUE(work_->Register(&c, req, &reply).ok());
    return reply.worker_id();
  }

  std::optional<v1::ShardLease> lease(int64_t worker) {
    grpc::ClientContext c;
    call(c);
    v1::LeaseRequest req;
    req.set_worker_id(worker);
    v1::LeaseReply reply;
    EXPECT_TRUE(work_->LeaseShard(&c, req, &reply).ok());
    if (!reply.has_shard()) return std::nullopt;
    return reply.lease();
  }
};

TEST_F(Coordinator, CallsWithoutTheTokenAreRefusedAndCounted) {
  {
    grpc::ClientContext c;
    c.set_deadline(std::chrono::system_clock::now() + 10s);
    v1::ListJobsReply reply;
    EXPECT_EQ(jobs_->ListJobs(&c, v1::ListJobsRequest(), &reply).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  }
  {
    grpc::ClientContext c;
    call(c, "wrong-token");
    v1::RegisterRequest req;
    req.set_protocol_version(mapfw::proto::kProtocolVersion);
    v1::RegisterReply reply;
    EXPECT_EQ(work_->Register(&c, req, &reply).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  }
  const std::string metrics = mapfw::test::http_get(server_->metrics_port());
  EXPECT_NE(metrics.find("mapfw_rpc_unauthenticated_total{method=\"ListJobs\"} 1"), std::string::npos) << metrics;
  EXPECT_NE(metrics.find("mapfw_rpc_unauthenticated_total{method=\"Register\"} 1"), std::string::npos);
  EXPECT_NE(metrics.find("mapfw_unauthenticated_calls 2"), std::string::npos);
}

TEST_F(Coordinator, InvalidSpecIsRefusedNamingTheField) {
  auto c = client();
  auto spec = mapfw::test::generated_job("random", 2, {4}, 1, {"greedy"}, 4);
  spec.set_agents(0, 0);
  try {
    c.submit(spec);
    FAIL() << "accepted a spec with 0 agents";
  } catch (const mapfw::client::RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(std::string(e.what()).find("agents[0]"), std::string::npos) << e.what();
  }
  spec = mapfw::test::generated_job("random", 2, {4}, 1, {"no-such-solver"}, 4);
  try {
    c.submit(spec);
    FAIL() << "accepted an unknown solver";
  } catch (const mapfw::client::RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(std::string(e.what()).find("solvers[0].name"), std::string::npos) << e.what();
  }
  spec = mapfw::test::generated_job("random", 2, {4}, 1, {"greedy"}, 4);
  spec.mutable_solvers(0)->set_model_hash("00ff");
  try {
    c.submit(spec);
    FAIL() << "accepted a model that was never uploaded";
  } catch (const mapfw::client::RpcError& e) {
    EXPECT_NE(std::string(e.what()).find("solvers[0].model_hash"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(c.list().empty());
}

TEST_F(Coordinator, DuplicateAndTruncatedCompletionsKeepEveryEpisodeOnce) {
  auto c = client();
  const auto spec = mapfw::test::generated_job("random", 2, {4, 8}, 3, {"greedy"}, 6);  // 12 episodes, 2 shards
  const auto submitted = c.submit(spec);
  EXPECT_EQ(submitted.shards(), 2);
  const int64_t w = register_worker();
  auto a = lease(w);
  auto b = lease(w);
  ASSERT_TRUE(a && b);
  EXPECT_TRUE(a->has_spec());
  const auto rows_a = run(spec, *a), rows_b = run(spec, *b);
  v1::CompleteReply reply;
  ASSERT_TRUE(complete(w, a->shard(), rows_a, reply).ok());
  EXPECT_TRUE(reply.accepted());
  // The same shard reported again (a worker retrying after a lost reply): dropped.
  reply.Clear();
  ASSERT_TRUE(complete(w, a->shard(), rows_a, reply).ok());
  EXPECT_TRUE(reply.duplicate());
  EXPECT_FALSE(reply.accepted());
  // A stream cut before its trailer stores nothing...
  reply.Clear();
  EXPECT_EQ(complete(w, b->shard(), {rows_b.begin(), rows_b.begin() + 3}, reply, StreamEnd::NoTrailer).error_code(),
            grpc::StatusCode::DATA_LOSS);
  EXPECT_EQ(c.get(submitted.job_id()).shards_completed(), 1);
  // ...and the whole result sent again is accepted.
  reply.Clear();
  ASSERT_TRUE(complete(w, b->shard(), rows_b, reply).ok());
  EXPECT_TRUE(reply.accepted());

  const auto status = c.get(submitted.job_id());
  EXPECT_EQ(status.state(), v1::DONE);
  EXPECT_EQ(status.episodes_done(), 12);
  const auto stored = c.results(submitted.job_id());
  EXPECT_EQ(mapfw::test::outcomes(stored), mapfw::test::outcomes(mapfw::worker::run_eval_job(spec)));
  const std::string metrics = mapfw::test::http_get(server_->metrics_port());
  EXPECT_NE(metrics.find("mapfw_shard_completions_total{outcome=\"duplicate\"} 1"), std::string::npos) << metrics;
  EXPECT_NE(metrics.find("mapfw_shard_completions_total{outcome=\"truncated\"} 1"), std::string::npos);
}

TEST_F(Coordinator, SilentWorkerLosesItsLeaseAndCancelledShardsAreReportedLost) {
  auto c = client();
  const auto job = c.submit(mapfw::test::generated_job("random", 1, {4}, 2, {"greedy"}, 1)).job_id();
  const int64_t silent = register_worker(), other = register_worker();
  auto first = lease(silent);
  ASSERT_TRUE(first);
  // No heartbeat: the reaper returns the shard to the queue after the lease time.
  // This bound is part of the test, not a hang guard: 25 of the fixture's 600 ms
  // leases, room for a loaded machine, yet half the default lease (30 s), so a reaper
  // that ignored the configured lease time would fail here.
  std::optional<v1::ShardLease> again;
  mapfw::test::eventually(
      [&] {
        auto l = lease(other);
        if (l && l->shard().shard_index() == first->shard().shard_index()) again = l;
        return again.has_value();
      },
      15s, 50ms);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->shard().attempt(), 2);
  c.cancel(job);
  grpc::ClientContext ctx;
  call(ctx);
  v1::HeartbeatRequest hb;
  hb.set_worker_id(other);
  *hb.add_held() = again->shard();
  v1::HeartbeatReply reply;
  ASSERT_TRUE(work_->Heartbeat(&ctx, hb, &reply).ok());
  ASSERT_EQ(reply.lost_size(), 1);
  EXPECT_EQ(c.get(job).state(), v1::CANCELLED);
}

TEST_F(Coordinator, ModelsAreFetchedByContentHash) {
  const auto path = dir_ / "model.bin";
  std::string bytes(3 * 1024 * 1024 + 17, '\0');
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 131 % 251);
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  auto c = client();
  const auto up = c.upload_model(path.string());
  EXPECT_EQ(up.sha256(), mapfw::sha256_hex(bytes));
  EXPECT_FALSE(up.already_present());
  EXPECT_TRUE(c.upload_model(path.string()).already_present());

  grpc::ClientContext ctx;
  call(ctx);
  v1::FetchModelRequest req;
  req.set_sha256(up.sha256());
  auto reader = work_->FetchModel(&ctx, req);
  std::string got;
  v1::ModelChunk chunk;
  while (reader->Read(&chunk)) got += chunk.data();
  ASSERT_TRUE(reader->Finish().ok());
  EXPECT_EQ(got, bytes);
}

TEST_F(Coordinator, InProcessWorkersFinishAJobWithTheInProcessResults) {
  auto c = client();
  const auto spec = mapfw::test::generated_job("mazes", 3, {4, 8}, 4, {"greedy"}, 5);  // 24 episodes
  const auto job = c.submit(spec).job_id();
  std::vector<std::unique_ptr<mapfw::worker::Worker>> workers;
  std::vector<std::thread> threads;
  for (int i = 0; i < 2; ++i) {
    mapfw::worker::WorkerOptions o;
    o.coordinator = address_;
    o.token = kToken;
    o.cache_dir = (dir_ / ("cache" + std::to_string(i))).string();
    workers.push_back(std::make_unique<mapfw::worker::Worker>(o));
    threads.emplace_back([w = workers.back().get()] { w->run(); });
  }
  v1::JobStatus last;
  mapfw::test::eventually(
      [&] {
        last = c.get(job);
        return mapfw::client::job_finished(last.state());
      },
      mapfw::test::kHangGuard, 50ms);
  for (auto& w : workers) w->stop();
  for (auto& t : threads) t.join();
  ASSERT_EQ(last.state(), v1::DONE);
  EXPECT_EQ(mapfw::test::outcomes(c.results(job)), mapfw::test::outcomes(mapfw::worker::run_eval_job(spec)));
  int64_t episodes = 0;
  for (auto& w : workers) episodes += w->stats().episodes;
  EXPECT_EQ(episodes, 24);

  const std::string metrics = mapfw::test::http_get(server_->metrics_port());
  EXPECT_NE(metrics.find("mapfw_shards{mapfw_job=\"" + std::to_string(job) + "\",state=\"completed\"} 5"), std::string::npos)
      << metrics;
  EXPECT_NE(metrics.find("mapfw_success_rate{mapfw_job=\"" + std::to_string(job) +
                         "\",family=\"mazes\",solver=\"greedy\",model=\"none\",agents=\"4\",instance_scheme=\"pogema-numpy\"}"),
            std::string::npos);
  EXPECT_NE(metrics.find("mapfw_rows_stored 24"), std::string::npos);
  EXPECT_NE(metrics.find("mapfw_workers_live 2"), std::string::npos);
}

}  // namespace

namespace {

// TLS: with a certificate the coordinator speaks only TLS; a client that
// trusts the certificate gets through, a plaintext one does not.
TEST(CoordinatorTls, ServesTlsWhenGivenACertificate) {
  const auto dir = mapfw::test::scratch_dir("tls");
  const std::string key = (dir / "key.pem").string(), cert = (dir / "cert.pem").string();
  const std::string command = "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=127.0.0.1 "
                              "-addext subjectAltName=IP:127.0.0.1 -keyout " + key + " -out " + cert + " 2>/dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << "openssl (scripts/setup.sh installs it) could not make a certificate";
  mapfw::server::ServerOptions o;
  o.db_path = (dir / "tls.sqlite").string();
  o.token = kToken;
  o.tls.cert_file = cert;
  o.tls.key_file = key;
  mapfw::server::Server server(o);
  const std::string address = "127.0.0.1:" + std::to_string(server.port());
  mapfw::client::ClientOptions secure{address, kToken, {}, 30000};  // a TLS handshake on a loaded machine
  secure.tls.ca_file = cert;
  try {
    EXPECT_TRUE(mapfw::client::Client(secure).list().empty());
  } catch (const mapfw::client::RpcError& e) {
    FAIL() << "a client trusting the certificate was refused: " << e.what();
  }
  try {
    mapfw::client::Client({address, kToken, {}, 2000}).list();
    ADD_FAILURE() << "a plaintext client got through a TLS coordinator";
  } catch (const mapfw::client::RpcError& e) {
    EXPECT_TRUE(e.code() == grpc::StatusCode::UNAVAILABLE || e.code() == grpc::StatusCode::DEADLINE_EXCEEDED) << e.what();
  }
}

}  // namespace
