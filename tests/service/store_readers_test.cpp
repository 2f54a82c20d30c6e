// Reads through the store's read-only connections do not wait for its writer: shown on a real
// SQLite file by ordering, not by time. A commit hook, put on every connection this process
// opens (sqlite3_auto_extension), holds the committing connection inside its write transaction
// until the test lets it go; the reads run and return while it is held there.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <thread>

#include "mapfw/storage/store.hpp"
#include "store_test_util.hpp"

namespace {

using mapfw::storage::Store;
using mapfw::storage::StoreOptions;
namespace v1 = mapfw::v1;

std::string fresh_db(const std::string& name) { return mapfw::test::fresh_db_path("store-readers", name); }

// The next commit, once armed, waits inside the hook until released.
struct HeldCommit {
  std::mutex mutex;
  std::condition_variable changed;
  bool armed = false, inside = false, released = false;
};
HeldCommit held;

int hold_commit(void*) {
  std::unique_lock lock(held.mutex);
  if (!held.armed) return 0;
  held.armed = false;
  held.inside = true;
  held.changed.notify_all();
  // Only a safety valve: a store whose reads wait for the writer would otherwise hang here
  // for ever; with it, such a store fails the test's check that the writer was still inside.
  held.changed.wait_for(lock, std::chrono::seconds(60), [] { return held.released; });
  held.inside = false;
  return 0;  // go on committing
}

int install_hook(sqlite3* db, char**, const sqlite3_api_routines*) {
  sqlite3_commit_hook(db, hold_commit, nullptr);
  return SQLITE_OK;
}

class StoreReaders : public ::testing::Test {
 protected:
  void SetUp() override { sqlite3_auto_extension(reinterpret_cast<void (*)()>(install_hook)); }
  void TearDown() override { sqlite3_cancel_auto_extension(reinterpret_cast<void (*)()>(install_hook)); }
};

TEST_F(StoreReaders, AReadReturnsWhileTheWriterHoldsItsTransaction) {
  Store store(fresh_db("held"));
  ASSERT_GT(store.read_connections(), 0);  // the file is in WAL mode, so the reads have their own
  v1::JobSpec spec;
  spec.set_kind(v1::EVAL);
  spec.set_name("readers");
  spec.set_max_attempts(3);
  const int64_t job = store.create_job(spec, "random", 6, {{0, 3}, {3, 3}}, 1000);
  const int64_t worker = store.register_worker("w", 1, 1000);

  {
    std::lock_guard lock(held.mutex);
    held.inside = held.released = false;
    held.armed = true;
  }
  // The writer leases a shard: its transaction (shard leased, attempt, job running) stops at its commit.
  std::optional<mapfw::storage::Lease> lease;
  std::thread writer([&] { lease = store.lease_next(worker, 2000, 60000); });
  {
    std::unique_lock lock(held.mutex);
    held.changed.wait(lock, [] { return held.inside; });
  }

  const auto status = store.job_status(job);
  const auto jobs = store.list_jobs(10);
  const auto queued = store.queued();
  const auto spec_read = store.job_spec(job);
  const auto rows = store.rows_after(job, -1, 100);
  bool writer_still_inside = false;
  {
    std::lock_guard lock(held.mutex);
    writer_still_inside = held.inside;
    held.released = true;
  }
  held.changed.notify_all();
  writer.join();

  EXPECT_TRUE(writer_still_inside) << "the reads waited for the writer's transaction to end";
  // What the reads saw is the last commit: the lease in flight is not in it.
  ASSERT_TRUE(status);
  EXPECT_EQ(status->state(), v1::QUEUED);
  EXPECT_EQ(status->shards_pending(), 2);
  EXPECT_EQ(status->shards_leased(), 0);
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0].shards_pending(), 2);
  EXPECT_EQ(queued.jobs, 1);
  EXPECT_EQ(queued.shards, 2);
  ASSERT_TRUE(spec_read);
  EXPECT_EQ(spec_read->name(), "readers");
  EXPECT_TRUE(rows.empty());
  // Once committed, the next read sees it.
  ASSERT_TRUE(lease);
  const auto after = store.job_status(job);
  EXPECT_EQ(after->state(), v1::RUNNING);
  EXPECT_EQ(after->shards_leased(), 1);
  EXPECT_EQ(after->shards_pending(), 1);
}

TEST_F(StoreReaders, WithNoReadConnectionsTheReadsUseTheWriter) {
  // The former path, kept as the benchmark's baseline: still correct, only not concurrent.
  Store store(fresh_db("writer-only"), StoreOptions{0});
  EXPECT_EQ(store.read_connections(), 0);
  v1::JobSpec spec;
  spec.set_kind(v1::EVAL);
  spec.set_name("writer-only");
  const int64_t job = store.create_job(spec, "random", 3, {{0, 3}}, 1000);
  const int64_t worker = store.register_worker("w", 1, 1000);
  ASSERT_TRUE(store.lease_next(worker, 1000, 500));
  const auto status = store.job_status(job);
  ASSERT_TRUE(status);
  EXPECT_EQ(status->shards_leased(), 1);
  EXPECT_EQ(store.list_jobs(10).size(), 1u);
}

}  // namespace
