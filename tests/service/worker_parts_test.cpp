// The worker's shared state, each part on its own: the leases it holds (a scope guard per
// lease), the retry backoff, and the job cache (what it reports as known to the coordinator).
#include <gtest/gtest.h>

#include <stdexcept>

#include "mapfw/proto/job_spec.hpp"
#include "mapfw/worker/backoff.hpp"
#include "mapfw/worker/job_cache.hpp"
#include "mapfw/worker/lease_set.hpp"
#include "service_test_util.hpp"

namespace mapfw::worker {
namespace {

v1::ShardRef ref(int64_t job, int32_t shard, int32_t attempt = 1) {
  v1::ShardRef r;
  r.set_job_id(job);
  r.set_shard_index(shard);
  r.set_attempt(attempt);
  return r;
}

TEST(LeaseSet, ALeaseLeavesTheSetOnEveryExitPath) {
  LeaseSet set;
  {
    const LeaseSet::Lease a(set, ref(1, 0));
    EXPECT_EQ(set.refs().size(), 1u);
    try {
      const LeaseSet::Lease b(set, ref(1, 1));
      EXPECT_EQ(set.refs().size(), 2u);
      throw std::runtime_error("the shard's run failed");
    } catch (const std::runtime_error&) {
    }
    ASSERT_EQ(set.refs().size(), 1u);
    EXPECT_EQ(set.refs()[0].shard_index(), 0);
  }
  EXPECT_TRUE(set.refs().empty());
}

TEST(LeaseSet, LostLeasesAreAbortedAndMarkedOthersAreNot) {
  LeaseSet set;
  const LeaseSet::Lease kept(set, ref(1, 0)), lost(set, ref(1, 1)), old_attempt(set, ref(1, 2, 1));
  google::protobuf::RepeatedPtrField<v1::ShardRef> reply;
  *reply.Add() = ref(1, 1);
  *reply.Add() = ref(1, 2, 2);  // another attempt of shard 2: not the one this worker holds
  *reply.Add() = ref(9, 9);     // never held
  set.mark_lost(reply);
  EXPECT_TRUE(lost.lost());
  EXPECT_TRUE(lost.abort_flag()->load());
  EXPECT_FALSE(kept.lost());
  EXPECT_FALSE(kept.abort_flag()->load());
  EXPECT_FALSE(old_attempt.lost());
  EXPECT_EQ(lease_key(ref(3, 4, 5)), "3/4/5");
}

TEST(LeaseSet, StoppingAbortsHeldLeasesAndEveryLeaseTakenAfter) {
  LeaseSet set;
  const LeaseSet::Lease before(set, ref(1, 0));
  set.abort_all();
  EXPECT_TRUE(before.abort_flag()->load());
  EXPECT_FALSE(before.lost());  // aborted to be given back, not lost
  const LeaseSet::Lease after(set, ref(1, 1));
  EXPECT_TRUE(after.abort_flag()->load());
}

TEST(Backoff, DoublesUpToItsCapAndResets) {
  Backoff b(700);
  EXPECT_EQ(b.next(), 100);
  EXPECT_EQ(b.next(), 200);
  EXPECT_EQ(b.peek(), 400);
  EXPECT_EQ(b.next(), 400);
  EXPECT_EQ(b.next(), 700);
  EXPECT_EQ(b.next(), 700);
  b.reset();
  EXPECT_EQ(b.next(), 100);
}

v1::ShardLease lease_of(const v1::JobSpec& spec, int64_t job, bool with_spec, int32_t count = 2) {
  v1::ShardLease lease;
  *lease.mutable_shard() = ref(job, 0);
  lease.set_first_episode(0);
  lease.set_episode_count(count);
  if (with_spec) *lease.mutable_spec() = spec;
  return lease;
}

TEST(JobCache, AJobIsCheckedOnceAndReportedKnown) {
  const v1::JobSpec spec = proto::with_defaults(test::generated_job("random", 1, {2}, 2, {"greedy"}, 2));
  JobCache cache;
  const auto first = cache.of(lease_of(spec, 7, true));
  EXPECT_EQ(cache.known(), std::vector<int64_t>{7});
  EXPECT_EQ(cache.of(lease_of(spec, 7, false)), first);  // later leases carry no spec
  EXPECT_THROW(cache.of(lease_of(spec, 7, false, 1000)), std::exception);  // the range is checked each time
  EXPECT_THROW(cache.of(lease_of(spec, 8, false)), std::runtime_error);     // unknown and no spec
}

TEST(JobCache, ARefusedSpecDoesNotBecomeKnown) {
  // Before: the slot was made before the checks, so a refused job was reported known and
  // the coordinator sent its next lease without the spec ("no spec for an unknown job").
  v1::JobSpec bad = proto::with_defaults(test::generated_job("random", 1, {2}, 2, {"greedy"}, 2));
  bad.set_time_limit_s(1e300);
  JobCache cache;
  EXPECT_THROW(cache.of(lease_of(bad, 3, true)), std::exception);
  EXPECT_TRUE(cache.known().empty());
}

}  // namespace
}  // namespace mapfw::worker
