// The coordinator against hostile workers and clients over real loopback gRPC:
// completions from the wrong worker, for a failed shard, with more rows than the
// shard has or with impossible values; texts and lists beyond their bounds; a
// watch interval that would hold up shutdown; refused calls that each wrote to
// the database.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>

#include "mapfw/client/client.hpp"
#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/proto/job_spec.hpp"
#include "mapfw/proto/security.hpp"
#include "mapfw/server/server.hpp"
#include "mapfw/v1/service.grpc.pb.h"
#include "mapfw/worker/shard_runner.hpp"
#include "process.hpp"
#include "service_test_util.hpp"

namespace {

namespace v1 = mapfw::v1;
using namespace std::chrono_literals;

const std::string kToken = "limits-token";

class HostileCalls : public mapfw::test::LoopbackCoordinatorTest {
 protected:
  void SetUp() override { start(kToken); }

  int64_t submit(const v1::JobSpec& spec) {
    grpc::ClientContext c;
    call(c);
    v1::SubmitJobRequest req;
    *req.mutable_spec() = spec;
    v1::SubmitJobReply reply;
    EXPECT_TRUE(jobs_->SubmitJob(&c, req, &reply).ok());
    return reply.job_id();
  }
  grpc::Status register_worker(const std::string& name, int64_t& id) {
    grpc::ClientContext c;
    call(c);
    v1::RegisterRequest req;
    req.set_name(name);
    req.set_protocol_version(mapfw::proto::kProtocolVersion);
    v1::RegisterReply reply;
    const auto status = work_->Register(&c, req, &reply);
    id = reply.worker_id();
    return status;
  }
  int64_t worker() {
    int64_t id = 0;
    EXPECT_TRUE(register_worker("w", id).ok());
    return id;
  }
  v1::ShardLease lease(int64_t w) {
    grpc::ClientContext c;
    call(c);
    v1::LeaseRequest req;
    req.set_worker_id(w);
    v1::LeaseReply reply;
    EXPECT_TRUE(work_->LeaseShard(&c, req, &reply).ok());
    EXPECT_TRUE(reply.has_shard());
    return reply.lease();
  }
  v1::JobStatus status(int64_t job) {
    grpc::ClientContext c;
    call(c);
    v1::JobRef ref;
    ref.set_job_id(job);
    v1::JobStatus s;
    EXPECT_TRUE(jobs_->GetJob(&c, ref, &s).ok());
    return s;
  }
  double metric(const std::string& name) {
    const std::string text = mapfw::test::http_get(server_->metrics_port());
    const size_t at = text.find("\n" + name + " ");
    return at == std::string::npos ? -1 : std::stod(text.substr(at + name.size() + 2));
  }

  v1::JobSpec spec_ = mapfw::test::generated_job("random", 1, {4}, 6, {"greedy"}, 6);  // one shard of 6 episodes
};

TEST_F(HostileCalls, AWorkerOfAnotherProtocolVersionIsRefusedNamingIt) {
  // A version-1 worker reads no budget from a version-2 spec (time_limit_ms): refused, not run.
  grpc::ClientContext c;
  call(c);
  v1::RegisterRequest req;
  req.set_name("old");
  req.set_protocol_version(1);
  v1::RegisterReply reply;
  const auto s = work_->Register(&c, req, &reply);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << s.error_message();
  EXPECT_EQ(s.error_message().rfind("protocol_version", 0), 0u) << s.error_message();
}

TEST_F(HostileCalls, CompletionFromAWorkerThatDoesNotHoldTheLeaseIsRefused) {
  const int64_t job = submit(spec_);
  const int64_t holder = worker(), other = worker();
  const auto l = lease(holder);
  const auto rows = run(spec_, l);
  v1::CompleteReply reply;
  EXPECT_EQ(complete(other, l.shard(), rows, reply).error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(status(job).shards_completed(), 0);
  reply.Clear();
  EXPECT_TRUE(complete(holder, l.shard(), rows, reply).ok());
  EXPECT_TRUE(reply.accepted());
}

TEST_F(HostileCalls, CompletionForAFailedShardIsRefused) {
  spec_.set_max_attempts(1);
  const int64_t job = submit(spec_);
  const int64_t w = worker();
  const auto l = lease(w);
  const auto rows = run(spec_, l);
  {
    grpc::ClientContext c;
    call(c);
    v1::FailRequest req;
    req.set_worker_id(w);
    *req.mutable_shard() = l.shard();
    req.set_error("solver crashed");
    v1::FailReply fail;
    ASSERT_TRUE(work_->FailShard(&c, req, &fail).ok());
  }
  ASSERT_EQ(status(job).shards_failed(), 1);
  v1::CompleteReply reply;
  EXPECT_EQ(complete(w, l.shard(), rows, reply).error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(status(job).shards_completed(), 0);
  EXPECT_EQ(status(job).state(), v1::FAILED);
}

TEST_F(HostileCalls, MoreRowsThanTheShardHasAreRefusedAsTheyArrive) {
  submit(spec_);
  const int64_t w = worker();
  const auto l = lease(w);
  auto rows = run(spec_, l);
  rows.push_back(rows.front());  // 7 rows for 6 episodes
  v1::CompleteReply reply;
  // No trailer, no WritesDone: a server that waits for the end of the stream before
  // counting would only answer at the client's deadline.
  const auto s = complete(w, l.shard(), rows, reply, StreamEnd::Open);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
  EXPECT_NE(s.error_message().find("rows"), std::string::npos) << s.error_message();
}

TEST_F(HostileCalls, RowValuesAreValidated) {
  const int64_t job = submit(spec_);
  const int64_t w = worker();
  const auto l = lease(w);
  const auto good = run(spec_, l);
  auto expect_refused = [&](auto mutate, const std::string& field) {
    auto rows = good;
    mutate(rows[2]);
    v1::CompleteReply reply;
    const auto s = complete(w, l.shard(), rows, reply);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << field << ": " << s.error_message();
    EXPECT_NE(s.error_message().find(field), std::string::npos) << s.error_message();
  };
  expect_refused([](v1::EpisodeRow& r) { r.set_csr(2.0); }, "csr");
  expect_refused([](v1::EpisodeRow& r) { r.set_isr(std::nan("")); }, "isr");
  expect_refused([](v1::EpisodeRow& r) { r.set_soc(-5); }, "soc");
  expect_refused([](v1::EpisodeRow& r) { r.set_makespan(1 << 30); }, "makespan");
  expect_refused([](v1::EpisodeRow& r) { r.set_agents(99); }, "agents");
  expect_refused([](v1::EpisodeRow& r) { r.set_seed(12345); }, "seed");
  expect_refused([](v1::EpisodeRow& r) { r.set_map_name(std::string(5000, 'm')); }, "text");
  EXPECT_EQ(status(job).shards_completed(), 0);
  v1::CompleteReply reply;
  EXPECT_TRUE(complete(w, l.shard(), good, reply).ok());
  EXPECT_TRUE(reply.accepted());
}

TEST_F(HostileCalls, WorkerTextsAndListsAreBounded) {
  int64_t id = 0;
  EXPECT_EQ(register_worker(std::string(300, 'n'), id).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  submit(spec_);
  const int64_t w = worker();
  const auto l = lease(w);
  {
    grpc::ClientContext c;
    call(c);
    v1::FailRequest req;
    req.set_worker_id(w);
    *req.mutable_shard() = l.shard();
    req.set_error(std::string(5000, 'e'));
    v1::FailReply reply;
    EXPECT_EQ(work_->FailShard(&c, req, &reply).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  }
  {
    grpc::ClientContext c;
    call(c);
    v1::HeartbeatRequest req;
    req.set_worker_id(w);
    for (int i = 0; i < 5000; ++i) *req.add_held() = l.shard();
    v1::HeartbeatReply reply;
    EXPECT_EQ(work_->Heartbeat(&c, req, &reply).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  }
}

TEST_F(HostileCalls, WatchIntervalIsBoundedAndShutdownDoesNotWaitForIt) {
  const int64_t job = submit(spec_);
  {
    grpc::ClientContext c;
    call(c);
    v1::WatchJobRequest req;
    req.set_job_id(job);
    req.set_interval_ms(24 * 3600 * 1000);
    auto reader = jobs_->WatchJob(&c, req);
    v1::JobStatus s;
    while (reader->Read(&s)) {
    }
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  }
  // The longest interval allowed (a minute), then shutdown: the watch's wait ends by itself and
  // the handler returns OK. A wait that slept through the interval would still be asleep when
  // gRPC's shutdown gives up on its in-flight calls and cancels them, so the stream would end
  // with gRPC's error ("Cancelling all calls") instead; the status says which happened,
  // without timing anything.
  grpc::ClientContext c;
  mapfw::proto::prepare_call(c, kToken, 300s);
  v1::WatchJobRequest req;
  req.set_job_id(job);
  req.set_interval_ms(60000);
  auto reader = jobs_->WatchJob(&c, req);
  v1::JobStatus first;
  ASSERT_TRUE(reader->Read(&first));
  server_->shutdown();
  v1::JobStatus after;
  EXPECT_FALSE(reader->Read(&after)) << "the job did not change: nothing more to send";
  const grpc::Status end = reader->Finish();
  EXPECT_EQ(end.error_code(), grpc::StatusCode::OK) << "the watch did not end when the coordinator stopped: "
                                                    << end.error_message();
}

TEST_F(HostileCalls, RefusedCallsDoNotEachWriteTheDatabase) {
  const double before = metric("mapfw_store_row_changes");
  ASSERT_GE(before, 0);
  for (int i = 0; i < 200; ++i) {
    grpc::ClientContext c;
    call(c, "wrong-token");
    v1::ListJobsReply reply;
    EXPECT_EQ(jobs_->ListJobs(&c, v1::ListJobsRequest(), &reply).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  }
  const double after = metric("mapfw_store_row_changes");
  // Counted in memory and written once per reaper period: far fewer rows than calls.
  EXPECT_LT(after - before, 100) << "refused calls wrote " << after - before << " rows";
  EXPECT_EQ(metric("mapfw_unauthenticated_calls"), 200);
}

}  // namespace

namespace {

// GET /metrics with an optional Authorization header; the whole HTTP response.
std::string scrape(int port, const std::string& authorization) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string out;
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0) {
    std::string request = "GET /metrics HTTP/1.0\r\nHost: 127.0.0.1\r\n";
    if (!authorization.empty()) request += "Authorization: " + authorization + "\r\n";
    request += "\r\n";
    if (write(fd, request.data(), request.size()) == static_cast<ssize_t>(request.size())) {
      char buf[4096];
      ssize_t n;
      while ((n = read(fd, buf, sizeof(buf))) > 0) out.append(buf, static_cast<size_t>(n));
    }
  }
  close(fd);
  return out;
}

TEST(MetricsEndpoint, ATokenIsRequiredWhenOneIsSet) {
  const auto dir = mapfw::test::scratch_dir("metrics-token");
  mapfw::server::ServerOptions o;
  o.db_path = (dir / "c.sqlite").string();
  o.metrics_address = "127.0.0.1:0";
  o.metrics_token = "scrape-secret";
  o.token = kToken;
  mapfw::server::Server server(o);
  EXPECT_EQ(scrape(server.metrics_port(), "").find("mapfw_rows_stored"), std::string::npos);
  EXPECT_NE(scrape(server.metrics_port(), "").find("401"), std::string::npos);
  // HTTP basic auth, any user name, the token as the password (base64 of "prometheus:scrape-secret").
  EXPECT_NE(scrape(server.metrics_port(), "Basic cHJvbWV0aGV1czpzY3JhcGUtc2VjcmV0").find("mapfw_rows_stored"),
            std::string::npos);
  // base64 of "prometheus:wrong"
  EXPECT_EQ(scrape(server.metrics_port(), "Basic cHJvbWV0aGV1czp3cm9uZw==").find("mapfw_rows_stored"), std::string::npos);
}

TEST(TokenFile, ReadableByOthersIsWarnedAbout) {
  const auto dir = mapfw::test::scratch_dir("token-mode");
  const auto path = (dir / "token").string();
  { std::ofstream(path) << "secret\n"; }
  ::chmod(path.c_str(), 0644);
  const std::string warning = mapfw::proto::token_file_warning(path);
  EXPECT_NE(warning.find(path), std::string::npos) << warning;
  EXPECT_NE(warning.find("0644"), std::string::npos) << warning;
  ::chmod(path.c_str(), 0600);
  EXPECT_EQ(mapfw::proto::token_file_warning(path), "");
  EXPECT_EQ(mapfw::proto::load_token(path), "secret");
  // Group-readable for this process's own group (a Kubernetes Secret through fsGroup): fine.
  ::chmod(path.c_str(), 0640);
  ASSERT_EQ(::chown(path.c_str(), static_cast<uid_t>(-1), ::getegid()), 0);
  EXPECT_EQ(mapfw::proto::token_file_warning(path), "");
  // For another group: warned about (changing a file's group to one we are not in needs root).
  if (::geteuid() == 0) {
    ASSERT_EQ(::chown(path.c_str(), static_cast<uid_t>(-1), ::getegid() + 4242), 0);
    EXPECT_NE(mapfw::proto::token_file_warning(path).find("0640"), std::string::npos);
  }
}

}  // namespace
