// The solver registry's model cache: the solvers made with one ModelCache run one loaded engine and
// are named by the SHA-256 of its content; solvers without a model load nothing.
#include <gtest/gtest.h>

#include <string>

#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/model/weights.hpp"

namespace mapfw::eval {
namespace {

const std::string kTiny = std::string(MAPFW_SOURCE_DIR) + "/models/tiny/model.mfw";

TEST(ModelCache, SolversOfOneCacheShareOneEngine) {
  SolverOptions o;
  o.model_path = kTiny;
  ModelCache models;
  const auto fast = make_solver("mapfw-fast", o, models);
  const auto slow = make_solver("mapfw-slow2", o, models);
  const auto shielded = make_solver("mapfw-fast+shield", o, models);
  EXPECT_EQ(models.loaded(), 1u);
  EXPECT_EQ(solver_model_hash("mapfw-fast", o, models), model::content_sha256(model::read_weights(kTiny)));
  EXPECT_EQ(models.loaded(), 1u);
  o.threads = 2;  // another engine: its thread pool differs
  make_solver("mapfw-fast", o, models);
  EXPECT_EQ(models.loaded(), 2u);
}

TEST(ModelCache, SolversWithoutAModelLoadNothing) {
  ModelCache models;
  for (const char* name : {"greedy", "pibt", "lacam"}) {
    EXPECT_NE(make_solver(name, {}, models), nullptr) << name;
    EXPECT_EQ(solver_model_hash(name, {}, models), "") << name;
  }
  EXPECT_EQ(models.loaded(), 0u);
}

}  // namespace
}  // namespace mapfw::eval
