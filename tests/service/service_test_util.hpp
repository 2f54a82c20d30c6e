#pragma once
// Helpers of the service tests: job specs on generated maps, a coordinator on
// loopback for in-process RPC fixtures (with the one completion stream and the one
// in-process shard run they share), loopback HTTP scrapes, and row comparison that
// ignores wall time. Tests that include it link mapfw_server and mapfw_worker.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/proto/job_spec.hpp"
#include "mapfw/proto/security.hpp"
#include "mapfw/server/server.hpp"
#include "mapfw/v1/service.grpc.pb.h"
#include "mapfw/v1/service.pb.h"
#include "mapfw/worker/shard_runner.hpp"
#include "process.hpp"

namespace mapfw::test {

// The decentralised expert when the eval registry has it (solvers layer), else the greedy baseline.
inline std::string stepwise_solver() { return eval::solver_exists("pibt") ? "pibt" : "greedy"; }

// An eval spec on `maps` generated maps of `family`, seeds 0 .. seeds-1 (none for 0);
// every other field unset, for with_defaults to fill.
inline v1::JobSpec eval_job(const std::string& family, int maps, const std::vector<int>& agents, int seeds,
                            const std::vector<std::string>& solvers) {
  v1::JobSpec spec;
  spec.set_kind(v1::EVAL);
  auto* g = spec.mutable_instances()->mutable_generated();
  g->set_family(family);
  g->set_count(maps);
  for (int a : agents) spec.add_agents(a);
  for (int s = 0; s < seeds; ++s) spec.add_seeds(static_cast<uint64_t>(s));
  for (const auto& s : solvers) spec.add_solvers()->set_name(s);
  return spec;
}

// eval_job named "test", with a horizon of 64 and the given shard size.
inline v1::JobSpec generated_job(const std::string& family, int maps, std::vector<int> agents, int seeds,
                                 std::vector<std::string> solvers, int shard_size) {
  v1::JobSpec spec = eval_job(family, maps, agents, seeds, solvers);
  spec.set_name("test");
  spec.set_horizon(64);
  spec.set_shard_size(shard_size);
  return spec;
}

// The base of the in-process RPC fixtures: a coordinator on a free loopback port with a
// fresh database in the test's own scratch folder, and Jobs and Work stubs to it over
// real gRPC. A fixture's SetUp calls start().
class LoopbackCoordinatorTest : public ::testing::Test {
 protected:
  // `adjust` sets options (lease times, ...) before the server opens.
  void start(const std::string& token, const std::function<void(server::ServerOptions&)>& adjust = {}) {
    token_ = token;
    dir_ = scratch_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    server::ServerOptions o;
    o.db_path = (dir_ / "coordinator.sqlite").string();
    o.metrics_address = "127.0.0.1:0";
    o.token = token;
    o.solver_known = [](const std::string& n) { return eval::solver_exists(n); };
    if (adjust) adjust(o);
    server_ = std::make_unique<server::Server>(o);
    address_ = "127.0.0.1:" + std::to_string(server_->port());
    auto channel = grpc::CreateChannel(address_, grpc::InsecureChannelCredentials());
    jobs_ = v1::Jobs::NewStub(channel);
    work_ = v1::Work::NewStub(channel);
  }
  // Sets up a call with the fixture's token (or another) and a 10 s deadline.
  void call(grpc::ClientContext& c) { call(c, token_); }
  void call(grpc::ClientContext& c, const std::string& token) {
    proto::prepare_call(c, token, std::chrono::seconds(10));
  }

  // How complete() ends its CompleteShard stream.
  enum class StreamEnd {
    Trailer,    // the trailer (row count) and WritesDone: a worker's whole completion
    NoTrailer,  // WritesDone without the trailer: a worker that died mid-stream
    Open,       // neither: only a server that refuses as the rows arrive answers at once
  };
  // Streams one completion as `worker`: the header, the rows in one message, then `end`.
  grpc::Status complete(int64_t worker, const v1::ShardRef& ref, const std::vector<v1::EpisodeRow>& rows,
                        v1::CompleteReply& reply, StreamEnd end = StreamEnd::Trailer) {
    grpc::ClientContext c;
    call(c);
    auto writer = work_->CompleteShard(&c, &reply);
    v1::CompleteChunk header;
    *header.mutable_header()->mutable_shard() = ref;
    header.mutable_header()->set_worker_id(worker);
    writer->Write(header);
    v1::CompleteChunk batch;
    for (const auto& r : rows) *batch.mutable_rows()->add_rows() = r;
    writer->Write(batch);
    if (end == StreamEnd::Trailer) {
      v1::CompleteChunk trailer;
      trailer.mutable_trailer()->set_row_count(static_cast<int64_t>(rows.size()));
      writer->Write(trailer);
    }
    if (end != StreamEnd::Open) writer->WritesDone();
    return writer->Finish();
  }

  // The rows of a leased shard of `spec`, run in this process by the worker's shard runner.
  static std::vector<v1::EpisodeRow> run(const v1::JobSpec& spec_in, const v1::ShardLease& lease) {
    const auto spec = proto::with_defaults(spec_in);
    const auto maps = proto::load_job_maps(spec);
    worker::ShardWork work{&spec, &maps, lease.first_episode(), lease.episode_count(), lease.shard().shard_index()};
    return worker::run_eval_shard(work, {});
  }

  std::string token_;
  std::filesystem::path dir_;
  std::unique_ptr<server::Server> server_;
  std::string address_;
  std::unique_ptr<v1::Jobs::Stub> jobs_;
  std::unique_ptr<v1::Work::Stub> work_;
};

// GET http://127.0.0.1:port/path over a plain socket (bounded by the server closing).
inline std::string http_get(int port, const std::string& path = "/metrics") {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    close(fd);
    return "";
  }
  const std::string request = "GET " + path + " HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
  if (write(fd, request.data(), request.size()) < 0) {
    close(fd);
    return "";
  }
  std::string out;
  char buf[4096];
  ssize_t n;
  while ((n = read(fd, buf, sizeof(buf))) > 0) out.append(buf, static_cast<size_t>(n));
  close(fd);
  return out;
}

// Everything a row says about an episode except how long it took.
inline std::string outcome(const v1::EpisodeRow& r) {
  return std::to_string(r.episode_index()) + " " + r.solver() + " " + r.map_name() + " " + r.map_hash() + " " +
         std::to_string(r.agents()) + " " + std::to_string(r.seed()) + " csr=" + std::to_string(r.csr()) +
         " isr=" + std::to_string(r.isr()) + " soc=" + std::to_string(r.soc()) + " mk=" + std::to_string(r.makespan()) +
         " steps=" + std::to_string(r.steps());
}

inline std::vector<std::string> outcomes(const std::vector<v1::EpisodeRow>& rows) {
  std::vector<std::string> out;
  for (const auto& r : rows) out.push_back(outcome(r));
  return out;
}

}  // namespace mapfw::test
