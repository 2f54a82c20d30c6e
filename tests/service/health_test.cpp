// The coordinator's standard health service (grpc.health.v1) over loopback:
// SERVING while it accepts work, NOT_SERVING while it drains (no new leases,
// results and status still served), unreachable once stopped; the same seen
// through a real `mapfw serve` process, SIGTERM and `mapfw health`.
#include <gtest/gtest.h>

#include <thread>

#include "grpc/health/v1/health.grpc.pb.h"
#include "mapfw/client/client.hpp"
#include "mapfw/client/health.hpp"
#include "mapfw/proto/job_spec.hpp"
#include "mapfw/server/server.hpp"
#include "mapfw/v1/service.grpc.pb.h"
#include "process.hpp"
#include "service_test_util.hpp"

namespace {

namespace v1 = mapfw::v1;
using namespace std::chrono_literals;

const std::string kToken = "health-test-token";

mapfw::server::ServerOptions options(const std::filesystem::path& dir) {
  mapfw::server::ServerOptions o;
  o.db_path = (dir / "coordinator.sqlite").string();
  o.token = kToken;
  o.lease_ms = 5000;
  o.heartbeat_ms = 500;
  return o;
}

int64_t register_worker(v1::Work::Stub& work) {
  grpc::ClientContext c;
  mapfw::proto::prepare_call(c, kToken, 10s);
  v1::RegisterRequest req;
  req.set_name("probe");
  req.set_protocol_version(mapfw::proto::kProtocolVersion);
  v1::RegisterReply reply;
  EXPECT_TRUE(work.Register(&c, req, &reply).ok());
  return reply.worker_id();
}

v1::LeaseReply lease(v1::Work::Stub& work, int64_t worker) {
  grpc::ClientContext c;
  mapfw::proto::prepare_call(c, kToken, 10s);
  v1::LeaseRequest req;
  req.set_worker_id(worker);
  v1::LeaseReply reply;
  EXPECT_TRUE(work.LeaseShard(&c, req, &reply).ok());
  return reply;
}

TEST(Health, ServingWhileAcceptingWorkNotServingWhileDrainingGoneWhenStopped) {
  const auto dir = mapfw::test::scratch_dir("health-inprocess");
  auto server = std::make_unique<mapfw::server::Server>(options(dir));
  const std::string address = "127.0.0.1:" + std::to_string(server->port());

  // A probe carries no token: the health service must answer it anyway.
  auto health = grpc::health::v1::Health::NewStub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  {
    grpc::ClientContext c;
    c.set_deadline(std::chrono::system_clock::now() + 10s);
    grpc::health::v1::HealthCheckResponse reply;
    ASSERT_TRUE(health->Check(&c, {}, &reply).ok());
    EXPECT_EQ(reply.status(), grpc::health::v1::HealthCheckResponse::SERVING);
  }
  EXPECT_TRUE(mapfw::client::check_health(address, {}, 10000).ok());

  // Two shards; one leased before the drain, one left in the queue.
  mapfw::client::Client client({address, kToken, {}, 10000});
  const int64_t job = client.submit(mapfw::test::generated_job("random", 1, {4}, 4, {"greedy"}, 2)).job_id();
  auto work = v1::Work::NewStub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  const int64_t worker = register_worker(*work);
  const auto first = lease(*work, worker);
  ASSERT_TRUE(first.has_shard());

  EXPECT_FALSE(server->draining());
  server->drain();
  EXPECT_TRUE(server->draining());
  const auto answer = mapfw::client::check_health(address, {}, 10000);
  ASSERT_TRUE(answer.status.ok()) << answer.status.error_message();
  EXPECT_EQ(answer.serving, "NOT_SERVING");
  EXPECT_FALSE(answer.ok());
  // Draining: the queued shard is not handed out, but the held lease still
  // heartbeats and the job's status is still answered.
  EXPECT_FALSE(lease(*work, worker).has_shard());
  {
    grpc::ClientContext c;
    mapfw::proto::prepare_call(c, kToken, 10s);
    v1::HeartbeatRequest req;
    req.set_worker_id(worker);
    *req.add_held() = first.lease().shard();
    v1::HeartbeatReply reply;
    ASSERT_TRUE(work->Heartbeat(&c, req, &reply).ok());
    EXPECT_EQ(reply.lost_size(), 0);
  }
  const auto status = client.get(job);
  EXPECT_EQ(status.shards_leased(), 1);
  EXPECT_EQ(status.shards_pending(), 1);

  server->shutdown();
  server.reset();
  const auto gone = mapfw::client::check_health(address, {}, 2000);
  EXPECT_FALSE(gone.status.ok());
  EXPECT_EQ(mapfw::client::exit_code_for(gone.status.error_code()), mapfw::ExitCode::Unreachable) << gone.status.error_message();
}

// `mapfw serve --drain-ms`: SIGTERM turns health NOT_SERVING at once (seen by
// `mapfw health`, exit 1), the coordinator exits 0 after the drain, and then
// `mapfw health` reports it unreachable (exit 3).
TEST(Health, ServeProcessDrainsOnSigtermAndHealthCommandReportsEachState) {
  unsetenv("MAPFW_TOKEN");
  const auto dir = mapfw::test::scratch_dir("health-process");
  const std::string token = mapfw::test::write_token(dir);
  mapfw::test::Process serve({mapfw::test::mapfw_binary(), "serve", "--db", (dir / "c.sqlite").string(), "--port", "0",
                              "--no-metrics", "--token-file", token, "--drain-ms", "4000"},
                             (dir / "serve.log").string());
  const auto port = serve.wait_for("listening on 127\\.0\\.0\\.1:([0-9]+)");
  ASSERT_TRUE(port) << serve.output();
  const std::string address = "127.0.0.1:" + *port;
  auto health = [&](const std::string& log) {
    return mapfw::test::run_command({mapfw::test::mapfw_binary(), "health", "--coordinator", address, "--timeout-ms", "5000"},
                                    dir / log);
  };
  const auto [serving_rc, serving_out] = health("serving.log");
  EXPECT_EQ(serving_rc, 0) << serving_out;
  EXPECT_NE(serving_out.find(address + ": SERVING"), std::string::npos) << serving_out;

  serve.signal(SIGTERM);
  ASSERT_TRUE(serve.wait_for("draining for 4000 ms")) << serve.output();
  const auto [draining_rc, draining_out] = health("draining.log");
  EXPECT_EQ(draining_rc, 1) << draining_out;
  EXPECT_NE(draining_out.find("NOT_SERVING"), std::string::npos) << draining_out;

  EXPECT_EQ(serve.wait(30000), 0) << serve.output();
  EXPECT_NE(serve.output().find("mapfw serve: stopped"), std::string::npos) << serve.output();
  const auto [gone_rc, gone_out] = health("gone.log");
  EXPECT_EQ(gone_rc, 3) << gone_out;
}

}  // namespace
