// The short soak (CI): `mapfw bench soak` as users run it, a few hundred
// episodes with workers SIGKILLed while holding leases and the coordinator
// SIGKILLed and restarted twice. The command checks itself; this test reads
// its figures and, independently, the SQLite file it leaves.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "mapfw/storage/sqlite.hpp"
#include "mapfw/v1/service.pb.h"
#include "process.hpp"

namespace {

int64_t scalar(mapfw::storage::Database& db, const std::string& sql) {
  auto st = db.prepare(sql);
  EXPECT_TRUE(st.step()) << sql;
  return st.int64(0);
}

TEST(Soak, KilledWorkersAndARestartedCoordinatorLoseAndRepeatNothing) {
  const auto dir = mapfw::test::scratch_dir("soak");
  const auto [rc, out] = mapfw::test::run_command(
      {mapfw::test::mapfw_binary(), "bench", "soak", "--episodes", "400", "--datagen-episodes", "8", "--workers", "3",
       "--worker-kills", "6", "--coordinator-restarts", "2", "--shard-size", "10", "--pause-ms", "15", "--lease-ms", "2000",
       "--time-limit-s", "600", "--dir", (dir / "run").string(), "--json"},
      dir / "soak.log", 660000);
  ASSERT_EQ(rc, 0) << out;
  // The figures: the last line that is a JSON object (progress lines go to stderr, the same log).
  const size_t at = out.rfind("\n{");
  ASSERT_NE(at, std::string::npos) << out;
  const auto figures = nlohmann::json::parse(out.substr(at + 1, out.find('\n', at + 1) - at - 1));
  EXPECT_TRUE(figures["ok"].get<bool>()) << figures.dump(2);
  EXPECT_EQ(figures["episodes"], 400);
  EXPECT_EQ(figures["distinct_episodes"], 400);
  EXPECT_EQ(figures["worker_kills"].get<int>() + figures["kills_skipped"].get<int>(), 6);
  EXPECT_GE(figures["worker_kills"].get<int>(), 4) << "most kills should find a worker holding a lease";
  EXPECT_EQ(figures["coordinator_restarts"], 2);
  EXPECT_EQ(figures["datagen_shard_files"], 2);
  EXPECT_GE(figures["leases_expired"].get<int>(), 1) << "a killed worker's lease must have expired";
  EXPECT_EQ(figures["unexpected_worker_exits"], 0);

  // The file itself: both jobs done, every eval episode once, nothing left running.
  mapfw::storage::Database db((dir / "run" / "soak.sqlite").string());
  EXPECT_EQ(scalar(db, "SELECT COUNT(*) FROM jobs WHERE state = " + std::to_string(mapfw::v1::DONE)), 2);
  EXPECT_EQ(scalar(db, "SELECT COUNT(*) FROM episodes e JOIN jobs j ON j.id = e.job_id WHERE j.kind = " +
                           std::to_string(mapfw::v1::EVAL)),
            400);
  EXPECT_EQ(scalar(db, "SELECT COUNT(DISTINCT episode_index) FROM episodes"), 400);
  EXPECT_EQ(scalar(db, "SELECT COUNT(*) FROM attempts WHERE outcome = 'running'"), 0);
  EXPECT_EQ(scalar(db, "SELECT COUNT(*) FROM shards WHERE state != " + std::to_string(mapfw::v1::COMPLETED)), 0);
  EXPECT_EQ(scalar(db, "SELECT COUNT(*) FROM shard_files"), 2);
}

}  // namespace
