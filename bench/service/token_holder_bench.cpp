// The coordinator under one token holder (issue 30), each figure beside a baseline of the same
// run and printed as a ratio:
//  - GetJob latency of a small job while 32 clients WatchJob a big job at the minimum interval,
//    against the same GetJob on an idle coordinator;
//  - SubmitJob of a big job (default a million one-episode shards): its wall time, and the
//    GetJob latency of another job while it goes in, against the idle latency and against the
//    same on a coordinator whose reads share the writer's SQLite connection (the store before
//    it had read-only connections, store_read_connections 0);
//  - the peak resident memory of a `mapfw serve` during 3 concurrent model uploads, against the
//    bytes uploaded.
// Run: build/bench/service/token_holder_bench [SHARDS] [UPLOAD_MB]   (defaults 1000000 and 300; uploads of
// at most the coordinator's 1 GiB max_model_bytes)
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "mapfw/client/client.hpp"
#include "mapfw/proto/security.hpp"
#include "mapfw/server/server.hpp"
#include "mapfw/v1/service.grpc.pb.h"
#include "process.hpp"

namespace {

namespace v1 = mapfw::v1;
using Clock = std::chrono::steady_clock;
const std::string kToken = "bench-token";

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// A process's resident set now and at its peak (kB), and the peak's reset (Linux: clear_refs 5).
long status_kb(pid_t pid, const char* field) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(field, 0) == 0) return std::stol(line.substr(std::string(field).size()));
  return -1;
}
void reset_peak_rss(pid_t pid) { std::ofstream("/proc/" + std::to_string(pid) + "/clear_refs") << "5"; }

// A job of (about) `shards` one-episode shards: maps x seeds, a spec of a few KB.
v1::JobSpec one_episode_shards(int64_t shards) {
  const int64_t seeds = std::min<int64_t>(shards, 1000), maps = std::max<int64_t>(1, shards / seeds);
  v1::JobSpec spec;
  spec.set_kind(v1::EVAL);
  spec.set_name("bench");
  spec.mutable_instances()->mutable_generated()->set_family("empty");
  spec.mutable_instances()->mutable_generated()->set_count(static_cast<int>(maps));
  spec.add_agents(1);
  for (int64_t s = 0; s < seeds; ++s) spec.add_seeds(static_cast<uint64_t>(s));
  spec.add_solvers()->set_name("greedy");
  spec.set_shard_size(1);
  return spec;
}

struct Latency {
  double median = 0, p99 = 0, max = 0;
};
Latency summarize(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v[std::min(v.size() - 1, v.size() * 99 / 100)], v.back()};
}

// GetJob of `job`, `n` times back to back.
Latency get_latency(mapfw::client::Client& c, int64_t job, int n) {
  std::vector<double> ms;
  for (int i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    c.get(job);
    ms.push_back(ms_since(t0));
  }
  return summarize(ms);
}

// The idle GetJob latency of a small job, then the GetJob latency of that job polled every 5 ms
// while a job of `shards` shards is submitted, on the coordinator at `co`.
struct SubmitFigures {
  double submit_s = 0;
  Latency idle, beside;
  size_t polls = 0;
  int64_t small = 0, big = 0;
};
SubmitFigures submit_beside_poller(const mapfw::client::ClientOptions& co, int64_t shards) {
  mapfw::client::Client client(co);
  SubmitFigures f;
  f.small = client.submit(one_episode_shards(2)).job_id();
  f.idle = get_latency(client, f.small, 300);
  std::atomic<bool> submitting{true};
  std::vector<double> during;
  std::thread poller([&] {
    mapfw::client::Client c(co);
    while (submitting) {
      const auto t0 = Clock::now();
      c.get(f.small);
      during.push_back(ms_since(t0));
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  const auto t0 = Clock::now();
  f.big = client.submit(one_episode_shards(shards)).job_id();
  f.submit_s = ms_since(t0) / 1000;
  submitting = false;
  poller.join();
  f.beside = summarize(during);
  f.polls = during.size();
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  const int64_t shards = argc > 1 ? std::stoll(argv[1]) : 1000000;
  const int64_t upload_mb = argc > 2 ? std::stoll(argv[2]) : 300;
  const auto dir = std::filesystem::temp_directory_path() / ("mapfw-token-holder-bench-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  mapfw::server::ServerOptions o;
  o.db_path = (dir / "bench.sqlite").string();
  o.token = kToken;
  auto server = std::make_unique<mapfw::server::Server>(o);
  const std::string address = "127.0.0.1:" + std::to_string(server->port());
  const mapfw::client::ClientOptions co{address, kToken, {}, 600000};
  mapfw::client::Client client(co);

  // 1. Uploads: 3 at once, of upload_mb each, to a `mapfw serve` of its own (so that only the
  // coordinator's memory is measured, not the clients').
  {
    std::ofstream(dir / "token") << kToken << "\n";
    std::filesystem::permissions(dir / "token", std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
    // MAPFW_SERVE_BINARY: another build's mapfw (an older one gives the figure before a change).
    const char* other = std::getenv("MAPFW_SERVE_BINARY");
    mapfw::test::Process serve({other ? std::string(other) : mapfw::test::mapfw_binary(), "serve", "--db",
                                (dir / "uploads.sqlite").string(), "--port", "0", "--no-metrics", "--token-file",
                                (dir / "token").string()},
                               (dir / "serve.log").string());
    const auto port = serve.wait_for("listening on 127\\.0\\.0\\.1:([0-9]+)");
    if (!port) {
      std::fprintf(stderr, "mapfw serve did not start: %s\n", serve.output().c_str());
      return 1;
    }
    mapfw::client::ClientOptions uo{"127.0.0.1:" + *port, kToken, {}, 600000};
    std::vector<std::string> files;
    for (int k = 0; k < 3; ++k) {
      files.push_back((dir / ("model" + std::to_string(k))).string());
      std::ofstream out(files.back(), std::ios::binary);
      std::string block(1 << 20, static_cast<char>('a' + k));
      for (int64_t m = 0; m < upload_mb; ++m) {
        block[0] = static_cast<char>(m);
        out.write(block.data(), static_cast<std::streamsize>(block.size()));
      }
    }
    mapfw::client::Client(uo).list(1);  // the coordinator is up and has served a call
    reset_peak_rss(serve.pid());
    const long before = status_kb(serve.pid(), "VmRSS:");
    const auto t0 = Clock::now();
    std::vector<std::thread> uploads;
    for (const auto& f : files) uploads.emplace_back([&, f] { mapfw::client::Client(uo).upload_model(f); });
    for (auto& t : uploads) t.join();
    const double seconds = ms_since(t0) / 1000;
    const double grew_mb = (status_kb(serve.pid(), "VmHWM:") - before) / 1024.0;
    std::printf("uploads: 3 x %lld MB at once in %.1f s; the coordinator's peak resident set grew %.0f MB = %.3fx the %lld MB "
                "uploaded (from %.0f MB)\n",
                static_cast<long long>(upload_mb), seconds, grew_mb, grew_mb / (3.0 * upload_mb),
                static_cast<long long>(3 * upload_mb), before / 1024.0);
    for (const auto& f : files) std::filesystem::remove(f);
  }

  // 2. Idle GetJob baseline, then SubmitJob of the big job with a GetJob poller beside it: first
  // on a coordinator whose reads share the writer's connection (store_read_connections 0, the
  // store before it had read connections), then on this one.
  SubmitFigures shared_writer;
  {
    mapfw::server::ServerOptions wo = o;
    wo.db_path = (dir / "writer-only.sqlite").string();
    wo.store_read_connections = 0;
    mapfw::server::Server writer_only(wo);
    shared_writer = submit_beside_poller({"127.0.0.1:" + std::to_string(writer_only.port()), kToken, {}, 600000}, shards);
    writer_only.shutdown();
  }
  const SubmitFigures readers = submit_beside_poller(co, shards);
  const Latency& idle = readers.idle;
  const int64_t small = readers.small, big = readers.big;
  std::printf("GetJob idle: median %.3f ms, p99 %.3f ms, max %.3f ms (baseline)\n", idle.median, idle.p99, idle.max);
  for (const SubmitFigures* f : std::initializer_list<const SubmitFigures*>{&shared_writer, &readers})
    std::printf("SubmitJob of %lld shards, reads %s: %.2f s; GetJob of another job meanwhile: median %.3f ms, p99 %.1f ms, "
                "max %.1f ms = %.1fx the idle median (%zu polls)\n",
                static_cast<long long>(shards), f == &readers ? "on their own connections" : "through the writer's connection",
                f->submit_s, f->beside.median, f->beside.p99, f->beside.max, f->beside.max / idle.median, f->polls);
  std::printf("GetJob during the submit, own read connections against the writer's connection in this run: median %.3fx, "
              "p99 %.3fx, max %.3fx\n",
              readers.beside.median / shared_writer.beside.median, readers.beside.p99 / shared_writer.beside.p99,
              readers.beside.max / shared_writer.beside.max);

  // 3. 32 watchers of the big job at the minimum interval, each on a connection of its own.
  std::atomic<bool> watching{true};
  std::vector<std::thread> watchers;
  std::atomic<int64_t> updates{0};
  for (int k = 0; k < 32; ++k)
    watchers.emplace_back([&, k] {
      grpc::ChannelArguments args;
      args.SetInt("mapfw.watcher", k);  // distinct arguments: a connection each
      auto channel = grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args);
      auto stub = v1::Jobs::NewStub(channel);
      grpc::ClientContext c;
      mapfw::proto::prepare_call(c, kToken, std::chrono::seconds(600));
      v1::WatchJobRequest req;
      req.set_job_id(big);
      req.set_interval_ms(50);
      std::thread stopper([&] {
        while (watching) std::this_thread::sleep_for(std::chrono::milliseconds(20));
        c.TryCancel();
      });
      auto reader = stub->WatchJob(&c, req);
      v1::JobStatus s;
      while (reader->Read(&s)) ++updates;
      reader->Finish();
      stopper.join();
    });
  std::this_thread::sleep_for(std::chrono::seconds(2));  // the watchers are polling
  const Latency watched = get_latency(client, small, 300);
  watching = false;
  for (auto& t : watchers) t.join();
  std::printf("GetJob with 32 watchers of the %lld-shard job: median %.3f ms (%.2fx idle), p99 %.3f ms, max %.1f ms "
              "(%.1fx idle median)\n",
              static_cast<long long>(shards), watched.median, watched.median / idle.median, watched.p99, watched.max,
              watched.max / idle.median);
  server->shutdown();
  server.reset();
  std::filesystem::remove_all(dir);
  return 0;
}
