// Coordinator load and worker scaling, each next to a baseline of the same run:
//  - BM_LeaseComplete: lease + complete round trips of 16 simulated workers
//    (shards of one episode whose "work" is an instant fake row), against
//  - BM_Heartbeat: the cheapest authenticated RPC that writes (one UPDATE);
//  - BM_EmbeddedEpisodes/N: episodes per second of a real job through the
//    coordinator and N `mapfw work` processes (N=1 is the scaling baseline).
// Run: build/bench/service/service_bench --benchmark_counters_tabular=true (ratios printed at the end)
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>

#include "mapfw/client/client.hpp"
#include "mapfw/embedded/embedded.hpp"
#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/proto/job_spec.hpp"
#include "mapfw/proto/security.hpp"
#include "mapfw/server/server.hpp"
#include "mapfw/v1/service.grpc.pb.h"
#include "bench_summary.hpp"

namespace {

namespace v1 = mapfw::v1;
const std::string kToken = "bench-token";

struct Coordinator {
  std::filesystem::path dir = std::filesystem::temp_directory_path() / "mapfw-service-bench";
  std::unique_ptr<mapfw::server::Server> server;
  std::string address;

  Coordinator() {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    mapfw::server::ServerOptions o;
    o.db_path = (dir / "bench.sqlite").string();
    o.token = kToken;
    o.lease_ms = 60000;
    o.heartbeat_ms = 1000;
    server = std::make_unique<mapfw::server::Server>(o);
    address = "127.0.0.1:" + std::to_string(server->port());
  }
  // A job of `episodes` one-episode shards (no solver runs: rows are faked).
  void add_job(int episodes) {
    v1::JobSpec spec;
    spec.set_kind(v1::EVAL);
    spec.mutable_instances()->mutable_generated()->set_family("empty");
    spec.mutable_instances()->mutable_generated()->set_count(1);
    spec.add_agents(1);
    for (int s = 0; s < episodes; ++s) spec.add_seeds(static_cast<uint64_t>(s));
    spec.add_solvers()->set_name("greedy");
    spec.set_shard_size(1);
    mapfw::client::Client({address, kToken, {}, 60000}).submit(spec);
  }
};

Coordinator& coordinator() {
  static Coordinator c;
  return c;
}

// CPU seconds of this whole process (coordinator and simulated workers alike).
double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// Thread 0 measures the process CPU time around the timed loop and reports
// round trips per CPU second: unlike the wall-clock rate, it does not depend on
// how much of the machine other work leaves to this process.
class CpuRate {
 public:
  explicit CpuRate(const benchmark::State& state) : leader_(state.thread_index() == 0), start_(process_cpu_seconds()) {}
  void report(benchmark::State& state) const {
    if (!leader_) return;
    const double cpu = process_cpu_seconds() - start_;
    const double total = static_cast<double>(state.iterations()) * state.threads();
    state.counters["round_trips_per_cpu_s"] = cpu > 0 ? total / cpu : 0.0;
  }

 private:
  bool leader_;
  double start_;
};

struct SimWorker {
  std::unique_ptr<v1::Work::Stub> stub;
  int64_t id = 0;
  explicit SimWorker(const std::string& address)
      : stub(v1::Work::NewStub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()))) {
    grpc::ClientContext c;
    mapfw::proto::prepare_call(c, kToken, std::chrono::seconds(10));
    v1::RegisterRequest req;
    req.set_protocol_version(mapfw::proto::kProtocolVersion);
    v1::RegisterReply reply;
    stub->Register(&c, req, &reply);
    id = reply.worker_id();
  }
};

void BM_LeaseComplete(benchmark::State& state) {
  auto& c = coordinator();
  static std::once_flag once;
  std::call_once(once, [&] { c.add_job(60000); });
  SimWorker w(c.address);
  const CpuRate cpu(state);
  for (auto _ : state) {
    v1::LeaseReply lease;
    {
      grpc::ClientContext ctx;
      mapfw::proto::prepare_call(ctx, kToken, std::chrono::seconds(10));
      v1::LeaseRequest req;
      req.set_worker_id(w.id);
      req.add_known_jobs(1);
      w.stub->LeaseShard(&ctx, req, &lease);
    }
    if (!lease.has_shard()) {
      state.SkipWithError("ran out of shards");
      break;
    }
    grpc::ClientContext ctx;
    mapfw::proto::prepare_call(ctx, kToken, std::chrono::seconds(10));
    v1::CompleteReply reply;
    auto writer = w.stub->CompleteShard(&ctx, &reply);
    v1::CompleteChunk header, rows, trailer;
    *header.mutable_header()->mutable_shard() = lease.lease().shard();
    header.mutable_header()->set_worker_id(w.id);
    auto* row = rows.mutable_rows()->add_rows();
    row->set_episode_index(lease.lease().first_episode());
    row->set_solver("greedy");
    trailer.mutable_trailer()->set_row_count(1);
    writer->Write(header);
    writer->Write(rows);
    writer->Write(trailer);
    writer->WritesDone();
    if (!writer->Finish().ok() || !reply.accepted()) state.SkipWithError("completion refused");
  }
  state.counters["round_trips_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  cpu.report(state);
}
BENCHMARK(BM_LeaseComplete)->Threads(16)->UseRealTime()->MinTime(2.0);

void BM_Heartbeat(benchmark::State& state) {
  SimWorker w(coordinator().address);
  const CpuRate cpu(state);
  for (auto _ : state) {
    grpc::ClientContext ctx;
    mapfw::proto::prepare_call(ctx, kToken, std::chrono::seconds(10));
    v1::HeartbeatRequest req;
    req.set_worker_id(w.id);
    v1::HeartbeatReply reply;
    w.stub->Heartbeat(&ctx, req, &reply);
  }
  state.counters["round_trips_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  cpu.report(state);
}
BENCHMARK(BM_Heartbeat)->Threads(16)->UseRealTime()->MinTime(2.0);

void BM_EmbeddedEpisodes(benchmark::State& state) {
  // Episodes long enough (PIBT, 64-192 agents on the 33x46 warehouse, 10-30 ms
  // each) that the workers' compute, not the round trips, sets the pace:
  // 3 agent counts x 160 seeds = 480 episodes in 30 shards.
  v1::JobSpec spec;
  spec.set_kind(v1::EVAL);
  spec.mutable_instances()->mutable_generated()->set_family("warehouse");
  spec.mutable_instances()->mutable_generated()->set_count(1);
  for (int a : {64, 128, 192}) spec.add_agents(a);
  for (int s = 0; s < 160; ++s) spec.add_seeds(s);
  // PIBT when the eval registry has it (solvers layer), else the greedy baseline.
  spec.add_solvers()->set_name(mapfw::eval::solver_exists("pibt") ? "pibt" : "greedy");
  spec.set_shard_size(16);
  mapfw::embedded::EmbeddedOptions o;
  o.workers = static_cast<int>(state.range(0));
  o.worker_program = std::string(MAPFW_BINARY_DIR) + "/app/mapfw";
  int64_t episodes = 0;
  for (auto _ : state) {
    o.db_path = (coordinator().dir / ("embedded-" + std::to_string(o.workers) + ".sqlite")).string();
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(o.db_path + suffix);
    episodes += static_cast<int64_t>(mapfw::embedded::run_embedded(spec, o).jobs.at(0).rows.size());
  }
  state.counters["episodes_per_s"] = benchmark::Counter(static_cast<double>(episodes), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EmbeddedEpisodes)->Arg(1)->Arg(2)->Iterations(1)->Repetitions(3)->UseRealTime()->Unit(benchmark::kMillisecond);

// After the table: each figure as a ratio to its baseline from this run
// (the median of the repetitions where there are several).
void print_summary(const mapfw::bench::BenchResults& r) {
  using mapfw::bench::ratio;
  auto rate = [&](const std::string& name) {
    const double trips = r.counter(name, "round_trips_per_s");
    return trips > 0 ? trips : r.counter(name, "episodes_per_s");
  };
  const double lease = rate("BM_LeaseComplete"), heartbeat = rate("BM_Heartbeat");
  const double one = rate("BM_EmbeddedEpisodes/1"), two = rate("BM_EmbeddedEpisodes/2");
  if (lease > 0)
    std::printf("\nlease+complete, 16 simulated workers: %.0f round trips/s (goal >= 2000); Heartbeat %.0f/s; ratio %.3f\n",
                lease, heartbeat, ratio(lease, heartbeat));
  const double cpu_lease = r.counter("BM_LeaseComplete", "round_trips_per_cpu_s"),
               cpu_heartbeat = r.counter("BM_Heartbeat", "round_trips_per_cpu_s");
  if (cpu_lease > 0 && cpu_heartbeat > 0)
    std::printf("per CPU second of the process (coordinator + simulated workers): lease+complete %.0f, Heartbeat %.0f; ratio %.3f\n",
                cpu_lease, cpu_heartbeat, ratio(cpu_lease, cpu_heartbeat));
  if (one > 0)
    std::printf("embedded episodes/s (median of 3): 1 worker %.1f, 2 workers %.1f; ratio %.2f\n", one, two, ratio(two, one));
}

}  // namespace

int main(int argc, char** argv) { return mapfw::bench::run_benchmarks(argc, argv, print_summary); }
