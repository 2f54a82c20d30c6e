// The store under one token holder's load (issue 30): job status read from counts kept per job
// and state (never a pass over the job's shards), a big job's shards inserted in batches (a
// crash halfway is finished on reopen, and the job is not done before all its shards are in),
// and the queued work the coordinator bounds.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "mapfw/storage/sqlite.hpp"
#include "mapfw/storage/store.hpp"
#include "store_test_util.hpp"

namespace {

using mapfw::storage::Database;
using mapfw::storage::NewShard;
using mapfw::storage::Store;
namespace v1 = mapfw::v1;

std::string fresh_db(const std::string& name) { return mapfw::test::fresh_db_path("store-counts", name); }

// An eval job of `shards` one-episode shards.
int64_t one_episode_shards(Store& store, int shards, int max_attempts = 3) {
  v1::JobSpec spec;
  spec.set_kind(v1::EVAL);
  spec.set_name("t");
  spec.set_max_attempts(max_attempts);
  spec.set_shard_size(1);
  std::vector<NewShard> list;
  for (int i = 0; i < shards; ++i) list.push_back({i, 1});
  return store.create_job(spec, "random", shards, list, 1000);
}

std::vector<v1::EpisodeRow> row(int64_t episode) {
  std::vector<v1::EpisodeRow> rows(1);
  rows[0].set_episode_index(episode);
  rows[0].set_solver("greedy");
  rows[0].set_family("random");
  rows[0].set_agents(8);
  return rows;
}

// The counts by a pass over the shards, as job_status once computed them at every poll.
std::map<int, int64_t> recount(const std::string& path, int64_t job) {
  Database db(path);
  auto st = db.prepare("SELECT state, COUNT(*) FROM shards WHERE job_id=? GROUP BY state");
  st.bind(1, job);
  std::map<int, int64_t> out;
  while (st.step()) out[static_cast<int>(st.int64(0))] = st.int64(1);
  return out;
}

void expect_status_matches(Store& store, const std::string& path, int64_t job) {
  const auto s = store.job_status(job);
  ASSERT_TRUE(s);
  auto n = recount(path, job);
  EXPECT_EQ(s->shards_pending(), n[v1::PENDING]);
  EXPECT_EQ(s->shards_leased(), n[v1::LEASED]);
  EXPECT_EQ(s->shards_completed(), n[v1::COMPLETED]);
  EXPECT_EQ(s->shards_failed(), n[v1::SHARD_FAILED]);
  EXPECT_EQ(s->episodes_done(), n[v1::COMPLETED]);  // one episode a shard
}

TEST(StoreCounts, StatusCountsFollowEveryTransition) {
  const std::string path = fresh_db("transitions");
  Store store(path);
  const int64_t job = one_episode_shards(store, 25000, 1);  // three batches
  const int64_t other = one_episode_shards(store, 3);
  expect_status_matches(store, path, job);
  EXPECT_EQ(store.job_status(job)->shards_pending(), 25000);
  const int64_t w = store.register_worker("w", 1, 1000);
  std::vector<mapfw::storage::Lease> leases;
  for (int i = 0; i < 6; ++i) leases.push_back(*store.lease_next(w, 1000, 500));
  expect_status_matches(store, path, job);
  EXPECT_EQ(store.complete_shard(leases[0].ref, w, row(0), std::nullopt, 1100).outcome,
            mapfw::storage::CompleteOutcome::Accepted);
  EXPECT_TRUE(store.fail_shard(leases[1].ref, w, "boom", false, 1100));  // one attempt: failed
  EXPECT_TRUE(store.fail_shard(leases[2].ref, w, "", true, 1100));       // given back: pending
  EXPECT_EQ(store.expire_leases(2000), 3);                               // the other three: failed
  expect_status_matches(store, path, job);
  EXPECT_EQ(store.job_status(job)->shards_failed(), 4);
  EXPECT_EQ(store.job_status(job)->errors_size(), 4);
  EXPECT_TRUE(store.cancel_job(job, 3000));
  expect_status_matches(store, path, job);
  EXPECT_EQ(store.job_status(job)->shards_pending(), 0);
  // The other job's counts never moved.
  EXPECT_EQ(store.job_status(other)->shards_pending(), 3);
  EXPECT_EQ(store.queued().jobs, 1);
  EXPECT_EQ(store.queued().shards, 3);
}

TEST(StoreCounts, AJobWhoseShardsAreNotAllInIsNotDoneAndIsCompletedOnReopen) {
  const std::string path = fresh_db("interrupted");
  int64_t job = 0;
  {
    Store store(path);
    job = one_episode_shards(store, 5);
    // A coordinator stopped after the first batch: shards 3 and 4 never went in.
    {
      Database db(path);
      db.exec("DELETE FROM shards WHERE shard_index >= 3");
    }
    const int64_t w = store.register_worker("w", 1, 1000);
    for (int i = 0; i < 3; ++i) {
      const auto lease = store.lease_next(w, 1000, 5000);
      ASSERT_TRUE(lease);
      store.complete_shard(lease->ref, w, row(lease->first_episode), std::nullopt, 1100);
    }
    EXPECT_FALSE(store.lease_next(w, 1000, 5000));
    EXPECT_NE(store.job_status(job)->state(), v1::DONE) << "done with 2 of its 5 shards never made";
  }
  Store reopened(path);
  const auto s = reopened.job_status(job);
  EXPECT_EQ(s->shards_completed(), 3);
  EXPECT_EQ(s->shards_pending(), 2);
  const int64_t w = reopened.register_worker("w", 1, 2000);
  for (int i = 0; i < 2; ++i) {
    const auto lease = reopened.lease_next(w, 2000, 5000);
    ASSERT_TRUE(lease);
    EXPECT_EQ(lease->first_episode, 3 + i);
    reopened.complete_shard(lease->ref, w, row(lease->first_episode), std::nullopt, 2100);
  }
  EXPECT_EQ(reopened.job_status(job)->state(), v1::DONE);
}

}  // namespace
