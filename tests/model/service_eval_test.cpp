// A MAPF-World eval job through the service on loopback: the coordinator (the
// embedded one `mapfw eval --workers N` uses) stores the uploaded weight file,
// two real `mapfw work` processes fetch it by its sha256, run the episodes and
// stream the rows back. The rows must equal `eval::run_eval` in this process
// with the same weight file, episode for episode.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include "cli_runner.hpp"
#include "mapfw/client/embedded.hpp"
#include "mapfw/core/generators.hpp"
#include "mapfw/eval/runner.hpp"
#include "mapfw/model/weights.hpp"
#include "mapfw/proto/security.hpp"

namespace {

namespace fs = std::filesystem;
using Key = std::tuple<std::string, std::string, int, uint64_t>;  // solver, map, agents, seed

std::string metrics_text(double csr, double isr, long soc, int makespan, int steps) {
  std::ostringstream s;
  s << "csr " << csr << " isr " << isr << " soc " << soc << " makespan " << makespan << " steps " << steps;
  return s.str();
}

std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(ModelServiceEval, WorkersFetchTheModelByHashAndMatchTheInProcessEval) {
  const fs::path dir = mapfw::test::fresh_temp_dir("mapfw-model-service");
  // The workers inherit TMPDIR: their model cache starts empty, so the model is really fetched.
  setenv("TMPDIR", dir.c_str(), 1);
  const std::string model = (dir / "tiny.mapfw").string();
  mapfw::model::Weights weights = mapfw::model::random_weights(mapfw::model::ModelConfig::preset("tiny"), 21);
  mapfw::model::write_weights(model, weights);
  const std::string sha = mapfw::service::sha256_file(model);

  mapfw::client::EvalJob job;
  job.family = "random";
  job.maps = mapfw::generate_family("random", 2, 5);
  job.agents = {6};
  job.seeds = {0, 1};
  job.solvers = {"mapfw-fast", "mapfw-slow2", "mapfw-think2+sample", "mapfw-fast+shield"};
  job.horizon = 12;
  job.shard_size = 3;
  mapfw::client::EmbeddedOptions options;
  options.workers = 2;
  options.worker_program = std::string(MAPFW_BINARY_DIR) + "/app/mapfw";
  options.db_path = (dir / "service.sqlite").string();
  options.model_path = model;
  const auto result = mapfw::client::run_embedded(mapfw::client::make_eval_spec(job), options);
  ASSERT_EQ(result.rows.size(), 16u);

  std::map<Key, std::string> got, expected;
  for (const auto& r : result.rows) {
    EXPECT_EQ(r.model_hash(), sha) << r.solver();
    got[{r.solver(), r.map_name(), r.agents(), r.seed()}] =
        metrics_text(r.csr(), r.isr(), r.soc(), r.makespan(), r.steps());
  }
  // What the workers fetched, kept under the hash it was checked against.
  const fs::path cached = dir / "mapfw-worker-cache" / "models" / sha;
  ASSERT_TRUE(fs::exists(cached)) << cached;
  EXPECT_EQ(file_bytes(cached), file_bytes(model));

  for (const std::string& solver : job.solvers) {
    mapfw::eval::EvalConfig config;
    config.maps = job.maps;
    config.agents = job.agents;
    config.seeds = job.seeds;
    config.sim.max_steps = job.horizon;
    config.solver = solver;
    config.options.model_path = model;
    for (const auto& r : mapfw::eval::run_eval(config)) {
      ASSERT_EQ(r.error, "");
      expected[{r.solver, r.map_name, r.agents, r.seed}] = metrics_text(
          r.metrics.csr, r.metrics.isr, r.metrics.soc, r.metrics.makespan, r.metrics.steps);
    }
  }
  EXPECT_EQ(got, expected);
}

}  // namespace
