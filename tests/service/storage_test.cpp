// The coordinator's state machine on a real SQLite file: leases, expiry,
// idempotent completion, K failures, cancel, restart on the same file, migrations.
#include <gtest/gtest.h>

#include <filesystem>

#include "mapfw/storage/migrations.hpp"
#include "mapfw/storage/store.hpp"
#include "store_test_util.hpp"

namespace {

using mapfw::storage::CompleteOutcome;
using mapfw::storage::Store;
namespace v1 = mapfw::v1;

std::string fresh_db(const std::string& name) { return mapfw::test::fresh_db_path("storage", name); }

v1::JobSpec eval_spec(int max_attempts = 3) {
  v1::JobSpec spec;
  spec.set_kind(v1::EVAL);
  spec.set_name("t");
  spec.set_max_attempts(max_attempts);
  return spec;
}

std::vector<v1::EpisodeRow> rows_for(int64_t first, int count) {
  std::vector<v1::EpisodeRow> rows;
  for (int i = 0; i < count; ++i) {
    auto& r = rows.emplace_back();
    r.set_episode_index(first + i);
    r.set_solver("greedy");
    r.set_family("random");
    r.set_agents(8);
    r.set_csr(i % 2);
  }
  return rows;
}

int64_t two_shard_job(Store& store, int max_attempts = 3) {
  return store.create_job(eval_spec(max_attempts), "random", 6, {{0, 3}, {3, 3}}, 1000);
}

TEST(Store, LeasesShardsInOrderAndCompletesEachOnce) {
  Store store(fresh_db("order"));
  const int64_t job = two_shard_job(store);
  const int64_t w = store.register_worker("w", 1, 1000);
  auto a = store.lease_next(w, 1000, 500);
  auto b = store.lease_next(w, 1000, 500);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->ref.shard_index(), 0);
  EXPECT_EQ(b->ref.shard_index(), 1);
  EXPECT_EQ(a->ref.attempt(), 1);
  EXPECT_FALSE(store.lease_next(w, 1000, 500));
  EXPECT_EQ(store.job_status(job)->state(), v1::RUNNING);

  EXPECT_EQ(store.complete_shard(a->ref, w, rows_for(0, 3), std::nullopt, 1100).outcome, CompleteOutcome::Accepted);
  // The same result again (a retry after a lost reply) is dropped, not stored twice.
  EXPECT_EQ(store.complete_shard(a->ref, w, rows_for(0, 3), std::nullopt, 1200).outcome, CompleteOutcome::Duplicate);
  EXPECT_EQ(store.counter("duplicate_completions"), 1);
  EXPECT_EQ(store.row_count(job), 3);
  EXPECT_EQ(store.complete_shard(b->ref, w, rows_for(3, 3), std::nullopt, 1300).outcome, CompleteOutcome::Accepted);
  const auto status = store.job_status(job);
  EXPECT_EQ(status->state(), v1::DONE);
  EXPECT_EQ(status->episodes_done(), 6);
  EXPECT_EQ(store.row_count(job), 6);
}

TEST(Store, RejectsResultsThatDoNotCoverTheShard) {
  Store store(fresh_db("reject"));
  two_shard_job(store);
  const int64_t w = store.register_worker("w", 1, 0);
  auto a = store.lease_next(w, 0, 500);
  EXPECT_EQ(store.complete_shard(a->ref, w, rows_for(0, 2), std::nullopt, 1).outcome, CompleteOutcome::Rejected);
  EXPECT_EQ(store.complete_shard(a->ref, w, rows_for(1, 3), std::nullopt, 1).outcome, CompleteOutcome::Rejected);
  v1::ShardRef never = a->ref;
  never.set_attempt(2);
  EXPECT_EQ(store.complete_shard(never, w, rows_for(0, 3), std::nullopt, 1).outcome, CompleteOutcome::Rejected);
  EXPECT_EQ(store.complete_shard(a->ref, w, rows_for(0, 3), std::nullopt, 1).outcome, CompleteOutcome::Accepted);
}

TEST(Store, ExpiredLeaseRequeuesAndLateFirstResultWins) {
  Store store(fresh_db("expire"));
  const int64_t job = two_shard_job(store);
  const int64_t dead = store.register_worker("dead", 1, 0), alive = store.register_worker("alive", 1, 0);
  auto first = store.lease_next(dead, 0, 100);
  EXPECT_TRUE(store.extend_lease(first->ref, dead, 50, 100));   // heartbeat: now expires at 150
  EXPECT_EQ(store.expire_leases(120), 0);
  EXPECT_EQ(store.expire_leases(200), 1);
  EXPECT_FALSE(store.extend_lease(first->ref, dead, 210, 100));  // the dead worker lost it
  auto again = store.lease_next(alive, 210, 100);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->ref.shard_index(), 0);
  EXPECT_EQ(again->ref.attempt(), 2);
  // The presumed-dead worker reports first: its (valid) result is kept once,
  // and the second attempt's result becomes the duplicate.
  EXPECT_EQ(store.complete_shard(first->ref, dead, rows_for(0, 3), std::nullopt, 220).outcome, CompleteOutcome::Accepted);
  EXPECT_EQ(store.complete_shard(again->ref, alive, rows_for(0, 3), std::nullopt, 230).outcome, CompleteOutcome::Duplicate);
  EXPECT_EQ(store.row_count(job), 3);
  const auto status = store.job_status(job);
  ASSERT_GE(status->errors_size(), 1);
  EXPECT_NE(status->errors(0).find("lease expired"), std::string::npos);
}

TEST(Store, ShardFailingKTimesIsMarkedFailedWithTheErrors) {
  Store store(fresh_db("fail"));
  const int64_t job = store.create_job(eval_spec(2), "random", 3, {{0, 3}}, 0);
  const int64_t w = store.register_worker("w", 1, 0);
  auto a = store.lease_next(w, 0, 100);
  EXPECT_TRUE(store.fail_shard(a->ref, w, "solver crashed", false, 1));
  auto b = store.lease_next(w, 2, 100);
  ASSERT_TRUE(b);
  EXPECT_FALSE(store.fail_shard(a->ref, w, "stale attempt", false, 3));  // not the current attempt
  EXPECT_TRUE(store.fail_shard(b->ref, w, "solver crashed again", false, 3));
  EXPECT_FALSE(store.lease_next(w, 4, 100));
  const auto status = store.job_status(job);
  EXPECT_EQ(status->state(), v1::FAILED);
  EXPECT_EQ(status->shards_failed(), 1);
  EXPECT_EQ(status->errors_size(), 2);
}

TEST(Store, GiveBackRequeuesWithoutCountingAFailure) {
  Store store(fresh_db("giveback"));
  store.create_job(eval_spec(1), "random", 3, {{0, 3}}, 0);
  const int64_t w = store.register_worker("w", 1, 0);
  auto a = store.lease_next(w, 0, 100);
  EXPECT_TRUE(store.fail_shard(a->ref, w, "", true, 1));
  auto b = store.lease_next(w, 2, 100);  // max_attempts 1, still leasable
  ASSERT_TRUE(b);
  EXPECT_EQ(b->ref.attempt(), 2);
}

TEST(Store, CancelStopsLeasingAndRefusesResults) {
  Store store(fresh_db("cancel"));
  const int64_t job = two_shard_job(store);
  const int64_t w = store.register_worker("w", 1, 0);
  auto a = store.lease_next(w, 0, 100);
  EXPECT_TRUE(store.cancel_job(job, 1));
  EXPECT_FALSE(store.cancel_job(job + 100, 1));
  EXPECT_FALSE(store.lease_next(w, 2, 100));
  EXPECT_FALSE(store.extend_lease(a->ref, w, 2, 100));
  EXPECT_EQ(store.complete_shard(a->ref, w, rows_for(0, 3), std::nullopt, 3).outcome, CompleteOutcome::Rejected);
  EXPECT_EQ(store.job_status(job)->state(), v1::CANCELLED);
}

TEST(Store, ReopenedFileContinuesWhereItStopped) {
  const std::string path = fresh_db("reopen");
  int64_t job = 0, w = 0;
  v1::ShardRef held;
  {
    Store store(path);
    job = two_shard_job(store);
    w = store.register_worker("w", 1, 0);
    auto a = store.lease_next(w, 0, 1000);
    store.complete_shard(a->ref, w, rows_for(0, 3), std::nullopt, 1);
    held = store.lease_next(w, 2, 1000)->ref;
  }
  Store store(path);  // as after a coordinator restart
  EXPECT_TRUE(store.touch_worker(w, 10));
  EXPECT_TRUE(store.extend_lease(held, w, 10, 1000));
  EXPECT_EQ(store.complete_shard(held, w, rows_for(3, 3), std::nullopt, 20).outcome, CompleteOutcome::Accepted);
  EXPECT_EQ(store.row_count(job), 6);
  EXPECT_EQ(store.job_status(job)->state(), v1::DONE);
  auto spec = store.job_spec(job);
  ASSERT_TRUE(spec);
  EXPECT_EQ(spec->name(), "t");
}

TEST(Store, DatagenShardFileIsWrittenWithItsHash) {
  Store store(fresh_db("files"));
  v1::JobSpec spec = eval_spec();
  spec.set_kind(v1::DATAGEN);
  const int64_t job = store.create_job(spec, "random", 3, {{0, 3}}, 0);
  const int64_t w = store.register_worker("w", 1, 0);
  auto a = store.lease_next(w, 0, 100);
  EXPECT_EQ(store.complete_shard(a->ref, w, {}, std::nullopt, 1).outcome, CompleteOutcome::Rejected);
  mapfw::storage::ShardFile file{"rows.bin", std::string("\x01\x02\x03", 3), "abc"};
  EXPECT_EQ(store.complete_shard(a->ref, w, {}, file, 1).outcome, CompleteOutcome::Accepted);
  const auto path = store.shard_file_path(job, 0);
  ASSERT_TRUE(path);
  EXPECT_EQ(std::filesystem::file_size(*path), 3u);
  EXPECT_EQ(store.job_status(job)->shard_files(), 1);
}

TEST(Migrations, FreshFileReachesTheLatestVersionAndOldFilesAreUpgraded) {
  const std::string path = fresh_db("migrate");
  {
    mapfw::storage::Database db(path);
    mapfw::storage::migrate(db, 1);
    EXPECT_EQ(mapfw::storage::schema_version(db), 1);
  }
  Store store(path);  // opens and upgrades
  mapfw::storage::Database db(path);
  EXPECT_EQ(mapfw::storage::schema_version(db), mapfw::storage::latest_schema_version());
  store.add_counter("x", 2);
  EXPECT_EQ(store.counter("x"), 2);
}

TEST(Store, RowsKeepTheirInstanceSchemeAndGroupsNeverMixSchemes) {
  Store store(fresh_db("scheme"));
  const int64_t job = store.create_job(eval_spec(), "random", 3, {{0, 3}}, 0);
  const int64_t w = store.register_worker("w", 1, 0);
  auto a = store.lease_next(w, 0, 100);
  auto rows = rows_for(0, 3);
  rows[0].set_instance_scheme("pogema-numpy");
  rows[1].set_instance_scheme("pogema-numpy");  // rows[2]: a worker built before the field sends none
  ASSERT_EQ(store.complete_shard(a->ref, w, rows, std::nullopt, 1).outcome, CompleteOutcome::Accepted);
  const auto back = store.rows_after(job, -1, 10);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0].instance_scheme(), "pogema-numpy");
  EXPECT_EQ(back[2].instance_scheme(), "mapfw-xoshiro");
  const auto groups = store.success_rates();
  ASSERT_EQ(groups.size(), 2u);  // same job, family, solver and agents; two schemes
  EXPECT_EQ(groups[0].instance_scheme, "mapfw-xoshiro");
  EXPECT_EQ(groups[0].episodes, 1);
  EXPECT_EQ(groups[1].instance_scheme, "pogema-numpy");
  EXPECT_EQ(groups[1].episodes, 2);
}

TEST(Migrations, RowsStoredBeforeTheSchemeColumnReadAsTheOldScheme) {
  const std::string path = fresh_db("old-rows");
  {
    mapfw::storage::Database db(path);
    mapfw::storage::migrate(db, 2);
    db.exec(
        "INSERT INTO episodes(job_id, episode_index, shard_index, attempt, worker_id, solver, model_hash, family, "
        "map_name, map_hash, agents, seed, csr, isr, soc, makespan, steps, wall_ms) "
        "VALUES(1, 0, 0, 1, 1, 'pibt', '', 'random', 'm', '00', 8, 0, 1, 1, 10, 5, 5, 1.5)");
  }
  Store store(path);
  const auto rows = store.rows_after(1, -1, 10);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].solver(), "pibt");
  EXPECT_EQ(rows[0].instance_scheme(), "mapfw-xoshiro");
}

TEST(Migrations, AggregatesOfAVersion4FileGainTheirRowsModel) {
  const std::string path = fresh_db("v4-groups");
  {
    mapfw::storage::Database db(path);
    mapfw::storage::migrate(db, 4);
    // Two rows of a model solver, one of a solver without a model (an empty hash).
    for (const char* row : {"0, 'mapfw-fast', 'aa', 1", "1, 'mapfw-fast', 'aa', 0", "2, 'pibt', '', 1"})
      db.exec(std::string("INSERT INTO episodes(job_id, shard_index, attempt, worker_id, family, map_name, map_hash, agents, "
                          "seed, isr, soc, makespan, steps, wall_ms, episode_index, solver, model_hash, csr) "
                          "VALUES(1, 0, 1, 1, 'random', 'm', '00', 8, 0, 1, 10, 5, 5, 1.5, ") + row + ")");
  }
  Store store(path);
  const auto rates = store.success_rates();
  ASSERT_EQ(rates.size(), 2u);
  EXPECT_EQ(rates[0].solver, "mapfw-fast");
  EXPECT_EQ(rates[0].model_hash, "aa");
  EXPECT_EQ(rates[0].episodes, 2);
  EXPECT_DOUBLE_EQ(rates[0].csr_sum, 1.0);
  EXPECT_EQ(rates[1].solver, "pibt");
  EXPECT_EQ(rates[1].model_hash, "");
}

TEST(Store, LeaseAgesCountEachWorkersLeasesAndTheirOldestStart) {
  Store store(fresh_db("lease-ages"));
  const int64_t job = two_shard_job(store);
  const int64_t w = store.register_worker("w", 2, 0);
  EXPECT_TRUE(store.lease_ages().empty());
  auto a = store.lease_next(w, 100, 1000);
  auto b = store.lease_next(w, 250, 1000);
  auto ages = store.lease_ages();
  ASSERT_EQ(ages.size(), 1u);
  EXPECT_EQ(ages[0].job_id, job);
  EXPECT_EQ(ages[0].worker_id, w);
  EXPECT_EQ(ages[0].leases, 2);
  EXPECT_EQ(ages[0].oldest_started_ms, 100);
  ASSERT_EQ(store.complete_shard(a->ref, w, rows_for(0, 3), std::nullopt, 300).outcome, CompleteOutcome::Accepted);
  ages = store.lease_ages();
  ASSERT_EQ(ages.size(), 1u);
  EXPECT_EQ(ages[0].leases, 1);
  EXPECT_EQ(ages[0].oldest_started_ms, 250);
}

TEST(Migrations, RefusesAFileFromANewerBuild) {
  const std::string path = fresh_db("newer");
  {
    mapfw::storage::Database db(path);
    db.exec("PRAGMA user_version=999");
  }
  EXPECT_THROW(Store store(path), std::runtime_error);
}

TEST(Store, MetricAggregatesFollowTheStoredRowsAndSurviveAReopen) {
  const std::string path = fresh_db("aggregates");
  int64_t job = 0;
  {
    Store store(path);
    job = two_shard_job(store);
    const int64_t w = store.register_worker("w", 1, 0);
    auto a = store.lease_next(w, 0, 1000);
    auto b = store.lease_next(w, 0, 1000);
    ASSERT_EQ(store.complete_shard(a->ref, w, rows_for(0, 3), std::nullopt, 1).outcome, CompleteOutcome::Accepted);
    // A refused completion moves nothing.
    EXPECT_EQ(store.complete_shard(b->ref, w, rows_for(3, 2), std::nullopt, 2).outcome, CompleteOutcome::Rejected);
    ASSERT_EQ(store.complete_shard(b->ref, w, rows_for(3, 3), std::nullopt, 2).outcome, CompleteOutcome::Accepted);
    // A duplicate neither.
    EXPECT_EQ(store.complete_shard(a->ref, w, rows_for(0, 3), std::nullopt, 3).outcome, CompleteOutcome::Duplicate);
  }
  Store store(path);
  EXPECT_EQ(store.total_rows(), 6);
  const auto rates = store.success_rates();
  ASSERT_EQ(rates.size(), 1u);
  EXPECT_EQ(rates[0].job_id, job);
  EXPECT_EQ(rates[0].episodes, 6);
  EXPECT_DOUBLE_EQ(rates[0].csr_sum / rates[0].episodes, 2.0 / 6.0);  // csr i % 2 over 0,1,2 twice
  const auto counts = store.shard_state_counts();
  ASSERT_EQ(counts.size(), 1u);
  EXPECT_EQ(counts[0].state, "completed");
  EXPECT_EQ(counts[0].count, 2);
}

}  // namespace

namespace {

// The results database as people query it with sqlite3: words for states and kinds, the spec's
// fields as columns (not only jobs.spec, a protobuf blob), and the queries docs/service.md gives.
TEST(Store, ViewsAnswerTheCommonQuestionsInWords) {
  const std::string path = fresh_db("views");
  Store store(path);
  v1::JobSpec spec = eval_spec();
  spec.set_name("quick");
  spec.set_horizon(96);
  spec.set_time_limit_ms(250);
  spec.add_agents(8);
  spec.add_seeds(0);
  spec.add_seeds(1);
  spec.add_solvers()->set_name("greedy");
  auto* fast = spec.add_solvers();
  fast->set_name("mapfw-fast");
  fast->set_model_hash(std::string(64, 'a'));
  spec.mutable_instances()->mutable_generated()->set_family("random");
  spec.mutable_instances()->mutable_generated()->set_count(3);
  const int64_t job = store.create_job(spec, "random", 6, {{0, 3}, {3, 3}}, 1000);
  const int64_t w = store.register_worker("w", 1, 1000);
  auto a = store.lease_next(w, 1000, 500);
  ASSERT_EQ(store.complete_shard(a->ref, w, rows_for(0, 3), std::nullopt, 1200).outcome, CompleteOutcome::Accepted);
  store.cancel_job(job, 1500);

  mapfw::storage::Database db(path);
  auto j = db.prepare("SELECT kind, state, suite, horizon, time_limit_ms, solvers, model_hash, agents, seeds, maps, "
                      "episodes, episodes_stored FROM jobs_v WHERE job_id = ?");
  j.bind(1, job);
  ASSERT_TRUE(j.step());
  EXPECT_EQ(j.text(0), "eval");
  EXPECT_EQ(j.text(1), "cancelled");
  EXPECT_EQ(j.text(2), "quick");
  EXPECT_EQ(j.int64(3), 96);
  EXPECT_EQ(j.int64(4), 250);
  EXPECT_EQ(j.text(5), "greedy,mapfw-fast");
  EXPECT_EQ(j.text(6), std::string(64, 'a'));
  EXPECT_EQ(j.text(7), "8");
  EXPECT_EQ(j.text(8), "0,1");
  EXPECT_EQ(j.text(9), "generated random x3 from seed 0");
  EXPECT_EQ(j.int64(10), 6);
  EXPECT_EQ(j.int64(11), 3);  // a partial job says so

  // docs/service.md, "Querying the results database": CSR per solver and agents for a job.
  auto csr = db.prepare("SELECT solver, agents, COUNT(*) AS episodes, AVG(csr) AS csr FROM episodes_v "
                        "WHERE job_id = ? GROUP BY solver, agents ORDER BY solver, agents");
  csr.bind(1, job);
  ASSERT_TRUE(csr.step());
  EXPECT_EQ(csr.text(0), "greedy");
  EXPECT_EQ(csr.int64(1), 8);
  EXPECT_EQ(csr.int64(2), 3);
  EXPECT_DOUBLE_EQ(csr.real(3), 1.0 / 3);
  auto state = db.prepare("SELECT job_state, horizon, solved FROM episodes_v WHERE job_id = ? ORDER BY episode_index");
  state.bind(1, job);
  ASSERT_TRUE(state.step());
  EXPECT_EQ(state.text(0), "cancelled");
  EXPECT_EQ(state.int64(1), 96);
  EXPECT_EQ(state.int64(2), 0);  // csr 0
}

// A file written before the views existed gets its jobs' columns when it is opened.
TEST(Migrations, JobsOfAnOlderFileGetTheirSpecColumns) {
  const std::string path = fresh_db("views-backfill");
  {
    mapfw::storage::Database db(path);
    mapfw::storage::migrate(db, 5);
    v1::JobSpec spec = eval_spec();
    spec.set_horizon(64);
    auto st = db.prepare("INSERT INTO jobs(name, kind, state, family, spec, shards, episodes, max_attempts, created_ms) "
                         "VALUES('old', 1, 3, 'random', ?, 0, 0, 3, 0)");
    st.bind_blob(1, spec.SerializeAsString());
    st.run();
  }
  Store store(path);
  mapfw::storage::Database db(path);
  auto j = db.prepare("SELECT state, horizon FROM jobs_v WHERE name = 'old'");
  ASSERT_TRUE(j.step());
  EXPECT_EQ(j.text(0), "done");
  EXPECT_EQ(j.int64(1), 64);
}

}  // namespace
