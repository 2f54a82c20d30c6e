// The coordinator's disk fills up mid-job (RLIMIT_FSIZE on the real `mapfw serve`
// process: no file of it may grow). Writes fail with a clear error and nothing
// half-stored, reads still answer, workers keep their results and retry; once the
// limit is lifted (space is back) the job completes with every episode exactly once.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>

#include <algorithm>
#include <set>
#include <thread>

#include "mapfw/client/client.hpp"
#include "mapfw/worker/shard_runner.hpp"
#include "eventually.hpp"
#include "process.hpp"
#include "service_test_util.hpp"

namespace {

namespace v1 = mapfw::v1;
using mapfw::test::Process;
using namespace std::chrono_literals;

TEST(DiskFull, CoordinatorRefusesWritesClearlyAndTheJobCompletesOnceSpaceIsBack) {
  unsetenv("MAPFW_TOKEN");
  // Ignored signals stay ignored in the child: a write past the limit then fails with EFBIG
  // (as a full disk fails with ENOSPC) instead of killing the coordinator with SIGXFSZ.
  ::signal(SIGXFSZ, SIG_IGN);
  const auto dir = mapfw::test::scratch_dir("disk-full");
  const std::string token_file = mapfw::test::write_token(dir), db = (dir / "coordinator.sqlite").string();
  Process serve({mapfw::test::mapfw_binary(), "serve", "--db", db, "--port", "0", "--no-metrics", "--token-file",
                 token_file, "--lease-ms", "1500", "--heartbeat-ms", "300"},
                (dir / "serve.log").string());
  const auto port = serve.wait_for("listening on 127\\.0\\.0\\.1:([0-9]+)");
  ASSERT_TRUE(port) << serve.output();
  const std::string address = "127.0.0.1:" + *port;
  mapfw::client::Client client({address, "test-secret-token", {}, 10000});
  const auto spec = mapfw::test::generated_job("random", 2, {4}, 6, {"greedy"}, 3);  // 12 episodes, 4 shards
  const int64_t job = client.submit(spec).job_id();
  // A slow worker, so that the disk fills while it holds work.
  Process worker({mapfw::test::mapfw_binary(), "work", "--coordinator", address, "--token-file", token_file, "--name", "w",
                  "--pause-ms", "100"},
                 (dir / "work.log").string());
  v1::JobStatus s;
  mapfw::test::eventually([&] {
    s = client.get(job);
    return s.shards_completed() >= 1;
  });
  ASSERT_GE(s.shards_completed(), 1) << worker.output();

  // The disk is full from now on: no file may grow beyond what it holds.
  uintmax_t largest = 0;
  for (const char* suffix : {"", "-wal"}) {
    std::error_code ec;
    const uintmax_t n = std::filesystem::file_size(db + suffix, ec);
    if (!ec) largest = std::max(largest, n);
  }
  const rlimit full{static_cast<rlim_t>(largest), RLIM_INFINITY};
  ASSERT_EQ(::prlimit(serve.pid(), RLIMIT_FSIZE, &full, nullptr), 0);

  // The worker is told why, clearly, keeps its result and retries; the coordinator still answers reads.
  EXPECT_TRUE(worker.wait_for("disk is full|disk full|File too large|No space left", 120000)) << worker.output();
  const auto stuck = client.get(job);
  EXPECT_LT(stuck.shards_completed(), stuck.shards_total());
  EXPECT_NE(stuck.state(), v1::DONE);

  // Space is back.
  const rlimit unlimited{RLIM_INFINITY, RLIM_INFINITY};
  ASSERT_EQ(::prlimit(serve.pid(), RLIMIT_FSIZE, &unlimited, nullptr), 0);
  mapfw::test::eventually(
      [&] {
        s = client.get(job);
        return mapfw::client::job_finished(s.state());
      },
      mapfw::test::kHangGuard, 50ms);
  ASSERT_EQ(s.state(), v1::DONE) << serve.output() << worker.output();
  const auto rows = client.results(job);
  std::set<int64_t> indices;
  for (const auto& r : rows) indices.insert(r.episode_index());
  EXPECT_EQ(rows.size(), 12u);
  EXPECT_EQ(indices.size(), 12u);
  EXPECT_EQ(mapfw::test::outcomes(rows), mapfw::test::outcomes(mapfw::worker::run_eval_job(spec)));
  worker.signal(SIGTERM);
  EXPECT_EQ(worker.wait(), 0) << worker.output();
  ::signal(SIGXFSZ, SIG_DFL);
}

}  // namespace
