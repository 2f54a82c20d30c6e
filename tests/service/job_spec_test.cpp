// Job specs: defaults, field-naming validation errors, the episode enumeration.
#include <gtest/gtest.h>

#include <set>

#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/proto/job_spec.hpp"
#include "service_test_util.hpp"

namespace {

namespace v1 = mapfw::v1;
using mapfw::proto::SpecError;

v1::JobSpec good_spec() {
  return mapfw::proto::with_defaults(mapfw::test::eval_job("random", 3, {4, 8}, 2, {"greedy", "pibt"}));
}

std::string field_of(const v1::JobSpec& spec) {
  try {
    mapfw::proto::validate_job_spec(spec, [](const std::string& n) { return n == "greedy" || n == "pibt"; });
  } catch (const SpecError& e) {
    return e.field();
  }
  return "";
}

TEST(JobSpec, DefaultsAndAValidSpec) {
  const auto spec = good_spec();
  EXPECT_EQ(spec.spec_version(), 1u);
  EXPECT_EQ(spec.horizon(), 128);
  EXPECT_EQ(spec.max_attempts(), 3);
  EXPECT_EQ(field_of(spec), "");
  const auto maps = mapfw::proto::validate_job_spec(spec);
  EXPECT_EQ(maps.maps.size(), 3u);
  EXPECT_EQ(maps.family, "random");
  EXPECT_EQ(mapfw::proto::episode_count(spec, maps.maps.size()), 3 * 2 * 2 * 2);
}

TEST(JobSpec, BadFieldsAreNamed) {
  auto s = good_spec();
  s.set_agents(1, -3);
  EXPECT_EQ(field_of(s), "agents[1]");
  s = good_spec();
  s.mutable_instances()->mutable_generated()->set_family("moon");
  EXPECT_EQ(field_of(s), "instances.generated.family");
  s = good_spec();
  s.mutable_solvers(1)->set_name("nope");
  EXPECT_EQ(field_of(s), "solvers[1].name");
  s = good_spec();
  (*s.mutable_solvers(0)->mutable_params())["speed"] = "3";
  EXPECT_EQ(field_of(s), "solvers[0].params.speed");
  s = good_spec();
  s.set_shard_size(-1);
  EXPECT_EQ(field_of(s), "shard_size");
  s = good_spec();
  s.set_kind(v1::JOB_KIND_UNSPECIFIED);
  EXPECT_EQ(field_of(s), "kind");
  s = good_spec();
  s.set_spec_version(7);
  EXPECT_EQ(field_of(s), "spec_version");
  s = good_spec();
  s.clear_instances();
  EXPECT_EQ(field_of(s), "instances");
  s = good_spec();
  s.set_agents(0, 5000);  // more agents than a 21x21 map holds
  EXPECT_EQ(field_of(s), "agents");
}

TEST(JobSpec, MapFilesAndScenariosAreParsedWithTheirErrorsNamed) {
  v1::JobSpec s = good_spec();
  s.clear_agents();
  s.add_agents(2);
  auto* files = s.mutable_instances()->mutable_files();
  auto* map = files->add_maps();
  map->set_name("tiny.map");
  map->set_content("type octile\nheight 3\nwidth 4\nmap\n....\n.@..\n....\n");
  auto* scen = files->add_scens();
  scen->set_map_name("tiny");
  scen->set_content("version 1\n0\ttiny.map\t4\t3\t0\t0\t3\t2\t5\n0\ttiny.map\t4\t3\t3\t0\t0\t2\t5\n");
  s = mapfw::proto::with_defaults(s);
  map = s.mutable_instances()->mutable_files()->mutable_maps(0);  // with_defaults returned a new message
  scen = s.mutable_instances()->mutable_files()->mutable_scens(0);
  const auto maps = mapfw::proto::validate_job_spec(s);
  ASSERT_EQ(maps.maps.size(), 1u);
  EXPECT_EQ(maps.family, "custom");
  const auto inst = mapfw::proto::episode_instance(maps, {0, 2, 5, 0});
  EXPECT_EQ(inst.starts[0], maps.maps[0].grid.id(0, 0));  // from the scenario, whatever the seed
  EXPECT_EQ(inst.goals[1], maps.maps[0].grid.id(2, 0));

  map->set_content("type octile\nheight 3\nwidth 4\nmap\n....\n.?..\n....\n");
  EXPECT_EQ(field_of(s), "instances.files.maps[0].content");
  map->set_content("type octile\nheight 3\nwidth 4\nmap\n....\n.@..\n....\n");
  scen->set_map_name("other");
  EXPECT_EQ(field_of(s), "instances.files.scens[0].map_name");
  map->set_name("tiny.txt");
  EXPECT_EQ(field_of(s), "instances.files.maps[0].name");
}

TEST(JobSpec, EnumerationCoversEveryCombinationOnce) {
  const auto spec = good_spec();
  std::set<std::tuple<int, int, uint64_t, int>> seen;
  const int64_t n = mapfw::proto::episode_count(spec, 3);
  for (int64_t e = 0; e < n; ++e) {
    const auto k = mapfw::proto::episode_key(spec, e);
    seen.insert({k.map, k.agents, k.seed, k.solver});
  }
  EXPECT_EQ(static_cast<int64_t>(seen.size()), n);
  // Solvers innermost, maps outermost.
  EXPECT_EQ(mapfw::proto::episode_key(spec, 1).solver, 1);
  EXPECT_EQ(mapfw::proto::episode_key(spec, 8).map, 1);
}

}  // namespace

namespace {

// The protocol's rule for which solvers take a job's model agrees with the solver registry
// on every solver it lists and every spelling the model layer accepts.
TEST(JobSpec, SolversThatTakeTheModelAreThoseTheRegistryRunsOnIt) {
  std::vector<std::string> names;
  for (const auto& s : mapfw::eval::list_solvers()) names.push_back(s.name);
  for (const char* spelling : {"fast", "slow", "slow:3", "thinking:2", "think2", "mapfw-slow2+sample", "fast+argmax",
                               "fast+shield", "slow:2+sample+shield", "mapfw-think4", "fastest", "slowpoke", "mapfw-x"})
    names.push_back(spelling);
  int models = 0;
  for (const auto& n : names) {
    EXPECT_EQ(mapfw::proto::solver_takes_model(n), mapfw::eval::solver_is_model(n)) << n;
    models += mapfw::proto::solver_takes_model(n) ? 1 : 0;
  }
  EXPECT_GE(models, 10);
  EXPECT_FALSE(mapfw::proto::solver_takes_model("pibt"));
  EXPECT_FALSE(mapfw::proto::solver_takes_model("lacam"));
}

}  // namespace
