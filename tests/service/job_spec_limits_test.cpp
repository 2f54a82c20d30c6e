// Job specs built to hurt the coordinator: products that overflow, budgets that
// never end, counts that would be generated or inserted before being refused.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "allocation_cap.hpp"
#include "mapfw/proto/job_spec.hpp"
#include "service_test_util.hpp"

namespace {

namespace v1 = mapfw::v1;
using mapfw::proto::SpecError;

v1::JobSpec small_spec() { return mapfw::proto::with_defaults(mapfw::test::eval_job("random", 2, {4}, 0, {"pibt"})); }

// The field a validation error names, "" when the spec is accepted.
std::string refused_field(const v1::JobSpec& spec) {
  try {
    mapfw::proto::validate_job_spec(spec);
  } catch (const SpecError& e) {
    return e.field();
  }
  return "";
}

TEST(JobSpecLimits, EpisodeProductNeverWraps) {
  // 1000 maps x 10^6 agent counts x 10^5 seeds x 10^5 solvers = 10^19 > 2^63.
  v1::JobSpec spec = small_spec();
  spec.mutable_instances()->mutable_generated()->set_count(1000);
  spec.clear_agents();
  for (int i = 0; i < 1000000; ++i) spec.add_agents(1 + i % 4);
  spec.clear_seeds();
  for (int i = 0; i < 100000; ++i) spec.add_seeds(i);
  spec.clear_solvers();
  for (int i = 0; i < 100000; ++i) spec.add_solvers()->set_name("pibt");
  const int64_t n = mapfw::proto::episode_count(spec, 1000);
  EXPECT_GT(n, 50000000) << "a product beyond int64 must read as too many, not as " << n;
  EXPECT_NE(refused_field(spec), "");
}

TEST(JobSpecLimits, TooManyEpisodesIsRefusedBeforeAnyMapIsGenerated) {
  // 100000 maps x 1000 agent counts x 1000 seeds: refused from the counts alone. Generating the
  // maps first would build a vector of 100000 MapSpecs (tens of MB in one allocation).
  v1::JobSpec spec = small_spec();
  spec.mutable_instances()->mutable_generated()->set_count(100000);
  spec.clear_agents();
  for (int i = 0; i < 1000; ++i) spec.add_agents(1 + i % 4);
  spec.clear_seeds();
  for (int i = 0; i < 1000; ++i) spec.add_seeds(i);
  mapfw::test::AllocationCap cap(4 << 20);
  EXPECT_EQ(refused_field(spec), "agents");  // the product is reported on the agents list, as before
  EXPECT_LE(cap.largest_request(), size_t{4} << 20);
}

TEST(JobSpecLimits, ShardCountIsBounded) {
  // 1000 maps x 10 agent counts x 101 seeds = 1.01 million episodes, one per shard.
  v1::JobSpec spec = small_spec();
  spec.mutable_instances()->mutable_generated()->set_count(1000);
  spec.clear_agents();
  for (int a = 1; a <= 10; ++a) spec.add_agents(a);
  spec.clear_seeds();
  for (int i = 0; i < 101; ++i) spec.add_seeds(i);
  spec.set_shard_size(1);
  EXPECT_EQ(refused_field(spec), "shard_size");
  spec.set_shard_size(16);
  EXPECT_EQ(refused_field(spec), "");
}

TEST(JobSpecLimits, TimeLimitIsFiniteAndBounded) {
  v1::JobSpec spec = small_spec();
  for (double bad : {1e300, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN(), -1.0,
                     1e7}) {
    spec.set_time_limit_s(bad);
    EXPECT_EQ(refused_field(spec), "time_limit_s") << bad;
  }
  spec.set_time_limit_s(10);
  EXPECT_EQ(refused_field(spec), "");
  (*spec.mutable_solvers(0)->mutable_params())["time_limit_ms"] = "99999999999";
  EXPECT_EQ(refused_field(spec), "solvers[0].params.time_limit_ms");
  (*spec.mutable_solvers(0)->mutable_params())["time_limit_ms"] = "500x";
  EXPECT_EQ(refused_field(spec), "solvers[0].params.time_limit_ms");
  (*spec.mutable_solvers(0)->mutable_params())["time_limit_ms"] = "500";
  EXPECT_EQ(refused_field(spec), "");
}

TEST(JobSpecLimits, ListsAndTextsAreBounded) {
  v1::JobSpec spec = small_spec();
  for (int i = 0; i < 1001; ++i) spec.add_agents(4);
  EXPECT_EQ(refused_field(spec), "agents");
  spec = small_spec();
  for (int i = 0; i < 100; ++i) spec.add_solvers()->set_name("pibt");
  EXPECT_EQ(refused_field(spec), "solvers");
  spec = small_spec();
  spec.set_name(std::string(5000, 'n'));
  EXPECT_EQ(refused_field(spec), "name");
  spec = small_spec();
  spec.mutable_solvers(0)->set_model_hash("../../etc/passwd");
  EXPECT_EQ(refused_field(spec), "solvers[0].model_hash");
  spec.mutable_solvers(0)->set_model_hash(std::string(64, 'a'));
  EXPECT_EQ(refused_field(spec), "");
}

TEST(JobSpecLimits, MapCellsOfAJobAreBounded) {
  // 100000 generated 17x17..21x21 maps hold ~40 million cells: more than one job may keep in memory.
  v1::JobSpec spec = small_spec();
  spec.mutable_instances()->mutable_generated()->set_count(100000);
  mapfw::test::AllocationCap cap(4 << 20);
  EXPECT_EQ(refused_field(spec), "instances.generated.count");
  EXPECT_LE(cap.largest_request(), size_t{4} << 20);
}

}  // namespace

// The one budget field is time_limit_ms; an older spec's time_limit_s and per-solver
// params["time_limit_ms"] are read into it as the old worker read them, or refused.
// The message of the SpecError a spec gets ("" when accepted).
std::string refusal(const v1::JobSpec& spec) {
  try {
    mapfw::proto::validate_job_spec(spec);
  } catch (const SpecError& e) {
    return e.what();
  }
  return "";
}

TEST(JobSpecLimits, MapsAreCountedBeforeAnyIsParsed) {
  // 100,001 map files, and one maps.yaml of 100,001 maps: once parsed whole before "too many maps".
  v1::JobSpec files = small_spec();
  files.mutable_instances()->clear_generated();
  files.mutable_instances()->mutable_files()->set_family("custom");
  for (int i = 0; i < 100001; ++i) {
    auto* m = files.mutable_instances()->mutable_files()->add_maps();
    m->set_name("m" + std::to_string(i) + ".map");
    m->set_content("type octile\nheight 1\nwidth 2\nmap\n..\n");
  }
  mapfw::test::AllocationCap cap(64 << 20);
  EXPECT_NE(refusal(files).find("100001 maps, more than the 100000 one job may hold"), std::string::npos) << refusal(files);
  v1::JobSpec yaml = small_spec();
  yaml.mutable_instances()->clear_generated();
  std::string text;
  for (int i = 0; i < 100001; ++i) text += "m" + std::to_string(i) + ": |-\n  ..\n";
  auto* m = yaml.mutable_instances()->mutable_files()->add_maps();
  m->set_name("maps.yaml");
  m->set_content(text);
  EXPECT_NE(refusal(yaml).find("100001 maps, more than"), std::string::npos) << refusal(yaml);
}

TEST(JobSpecBudget, NewFieldIsBoundedAndNamed) {
  v1::JobSpec spec = small_spec();
  spec.set_time_limit_ms(-1);
  EXPECT_EQ(refused_field(spec), "time_limit_ms");
  spec.set_time_limit_ms(3600 * 1000 + 1);
  EXPECT_EQ(refused_field(spec), "time_limit_ms");
  spec.set_time_limit_ms(250);
  EXPECT_EQ(refused_field(spec), "");
  EXPECT_EQ(mapfw::proto::with_defaults(spec).time_limit_ms(), 250);
}

TEST(JobSpecBudget, OlderSecondsBecomeMilliseconds) {
  v1::JobSpec eval = mapfw::test::eval_job("random", 2, {4}, 0, {"pibt"});
  eval.set_time_limit_s(0.2);
  const auto read = mapfw::proto::with_defaults(eval);
  EXPECT_EQ(read.time_limit_ms(), 200);
  EXPECT_EQ(read.time_limit_s(), 0.0);
  EXPECT_EQ(refused_field(read), "");

  v1::JobSpec datagen = mapfw::test::eval_job("random", 2, {4}, 0, {});
  datagen.set_kind(v1::DATAGEN);
  datagen.set_time_limit_s(1.5);
  EXPECT_EQ(mapfw::proto::with_defaults(datagen).time_limit_ms(), 1500);
  // A value the old validation refused is left as it is, and refused naming the old field.
  datagen.set_time_limit_s(std::numeric_limits<double>::infinity());
  EXPECT_EQ(refused_field(mapfw::proto::with_defaults(datagen)), "time_limit_s");
}

TEST(JobSpecBudget, OlderSolverParametersFoldWhenTheyNameOneBudget) {
  // The docs' example of an older spec: only lacam names a budget, pibt reads none.
  v1::JobSpec spec = mapfw::test::eval_job("random", 2, {4}, 0, {"pibt", "lacam"});
  (*spec.mutable_solvers(1)->mutable_params())["time_limit_ms"] = "500";
  auto read = mapfw::proto::with_defaults(spec);
  EXPECT_EQ(read.time_limit_ms(), 500);
  EXPECT_TRUE(read.solvers(1).params().empty());
  EXPECT_EQ(refused_field(read), "");
  // A solver's parameter overrode the job's seconds for that solver: with every solver
  // giving one, the seconds reached no solver.
  (*spec.mutable_solvers(0)->mutable_params())["time_limit_ms"] = "500";
  spec.set_time_limit_s(10);
  read = mapfw::proto::with_defaults(spec);
  EXPECT_EQ(read.time_limit_ms(), 500);
  EXPECT_EQ(read.time_limit_s(), 0.0);
}

TEST(JobSpecBudget, TwoBudgetsInOneOlderSpecAreRefusedNamingTheField) {
  v1::JobSpec spec = mapfw::test::eval_job("random", 2, {4}, 0, {"pibt", "lacam"});
  spec.set_time_limit_s(2);  // pibt's budget
  (*spec.mutable_solvers(1)->mutable_params())["time_limit_ms"] = "500";
  const auto read = mapfw::proto::with_defaults(spec);
  EXPECT_EQ(read.time_limit_ms(), 0);  // left as it came, for the refusal to name
  try {
    mapfw::proto::validate_job_spec(read);
    ADD_FAILURE() << "two budgets were accepted";
  } catch (const SpecError& e) {
    EXPECT_EQ(e.field(), "solvers[1].params.time_limit_ms");
    EXPECT_NE(std::string(e.what()).find("one budget, time_limit_ms"), std::string::npos) << e.what();
  }
  // The new field and an older one that disagree: the same.
  v1::JobSpec both = mapfw::test::eval_job("random", 2, {4}, 0, {"lacam"});
  both.set_time_limit_ms(300);
  (*both.mutable_solvers(0)->mutable_params())["time_limit_ms"] = "400";
  EXPECT_EQ(refused_field(mapfw::proto::with_defaults(both)), "solvers[0].params.time_limit_ms");
}
