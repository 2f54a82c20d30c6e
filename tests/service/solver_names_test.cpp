// One solver-name grammar (core/solver_name.hpp): every entry point that asks whether a
// name is a MAPF-World solver answers alike, for names accepted and names refused. Before
// the grammar had one parser, the protocol said "slow:x" and "fast2" take a model while the
// model layer refused them.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "mapfw/core/solver_name.hpp"
#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/model/policy_spec.hpp"
#include "mapfw/proto/job_spec.hpp"

namespace {

struct NameCase {
  const char* name;
  bool model;  // a MAPF-World solver's name
};

constexpr NameCase kNames[] = {
    // accepted
    {"fast", true}, {"mapfw-fast", true}, {"slow", true}, {"slow:3", true}, {"slow3", true},
    {"mapfw-slow2", true}, {"thinking:2", true}, {"think2", true}, {"mapfw-think4", true},
    {"thinking:64", true}, {"slow:1", true}, {"mapfw-slow2+sample", true}, {"fast+argmax", true},
    {"fast+shield", true}, {"slow:2+sample+shield", true}, {"fast+sample+argmax", true},
    // refused: a bad horizon, a horizon on fast, an unknown option or mode
    {"slow:x", false}, {"slow:", false}, {"slow:0", false}, {"slow:65", false}, {"slow:-1", false},
    {"slow:+2", false}, {"think:2x", false}, {"thinking:2:3", false}, {"fast2", false}, {"fast:1", false},
    {"fast+turbo", false}, {"fast++shield", false}, {"slow+Sample", false}, {"fastest", false},
    {"slowpoke", false}, {"thinkx", false}, {"Fast", false}, {"mapfw-x", false}, {"mapfw-", false},
    {"", false}, {"mapfw-mapfw-fast", false}, {" fast", false},
    // other solvers
    {"pibt", false}, {"lacam", false}, {"greedy", false},
};

bool model_parses(const std::string& n) {
  try {
    mapfw::model::PolicySpec::parse(n);
    return true;
  } catch (const std::invalid_argument&) {
    return false;
  }
}

TEST(SolverNames, EveryEntryPointAcceptsOrRefusesEachNameAlike) {
  for (const NameCase& c : kNames) {
    const std::string n = c.name;
    SCOPED_TRACE("solver '" + n + "'");
    EXPECT_EQ(mapfw::parse_model_solver_name(n).name.has_value(), c.model);
    EXPECT_EQ(mapfw::model::is_model_solver(n), c.model);
    EXPECT_EQ(model_parses(n), c.model);
    EXPECT_EQ(mapfw::proto::solver_takes_model(n), c.model);
    EXPECT_EQ(mapfw::eval::solver_is_model(n), c.model);
    if (c.model) {
      EXPECT_TRUE(mapfw::eval::solver_exists(n));
      // The recorded name reads back as the same policy.
      const std::string canonical = mapfw::eval::canonical_solver_name(n);
      EXPECT_TRUE(mapfw::proto::solver_takes_model(canonical)) << canonical;
      EXPECT_EQ(mapfw::model::PolicySpec::parse(canonical), mapfw::model::PolicySpec::parse(n)) << canonical;
    } else {
      EXPECT_FALSE(mapfw::parse_model_solver_name(n).error.empty());
    }
  }
}

TEST(SolverNames, ARefusalNamesTheBadPartAndTheGrammar) {
  EXPECT_EQ(mapfw::parse_model_solver_name("slow:x").error, "horizon 'x' is not an integer in 1..64");
  EXPECT_EQ(mapfw::parse_model_solver_name("fast2").error, "fast takes no horizon");
  EXPECT_EQ(mapfw::parse_model_solver_name("fast+turbo").error, "unknown option '+turbo'");
  try {
    mapfw::model::PolicySpec::parse("mapfw-slow:0");
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "solver 'mapfw-slow:0': horizon '0' is not an integer in 1..64 (expected fast, slow[:H], "
                           "thinking[:H], optionally +sample, +shield)");
  }
}

}  // namespace
