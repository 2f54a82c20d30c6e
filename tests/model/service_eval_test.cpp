// A MAPF-World eval job through the service on loopback, as users run it:
// `mapfw serve`, two `mapfw work` processes with their own model caches, the
// weight file uploaded to the coordinator and the job submitted with its
// sha256; the workers fetch the model by that hash, run the episodes and
// stream the rows back. The rows must equal `eval::run_eval` in this process
// with the same weight file, episode for episode, for every mode.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <thread>
#include <tuple>

#include "mapfw/client/client.hpp"
#include "mapfw/client/embedded.hpp"
#include "mapfw/core/generators.hpp"
#include "mapfw/eval/runner.hpp"
#include "mapfw/model/weights.hpp"
#include "mapfw/proto/security.hpp"
#include "service/process.hpp"
#include "test_files.hpp"

namespace {

namespace fs = std::filesystem;
using Key = std::tuple<std::string, std::string, int, uint64_t>;  // solver, map, agents, seed

std::string metrics_text(double csr, double isr, long soc, int makespan, int steps) {
  std::ostringstream s;
  s << "csr " << csr << " isr " << isr << " soc " << soc << " makespan " << makespan << " steps " << steps;
  return s.str();
}

TEST(ModelServiceEval, WorkersFetchTheModelByHashAndMatchTheInProcessEval) {
  const fs::path dir = mapfw::test::scratch_dir("model-service-eval");
  const std::string token_file = mapfw::test::write_token(dir);
  const std::string model = (dir / "tiny.mapfw").string();
  mapfw::model::Weights weights = mapfw::model::random_weights(mapfw::model::ModelConfig::preset("tiny"), 21);
  mapfw::model::write_weights(model, weights);
  const std::string sha = mapfw::service::sha256_file(model);

  mapfw::test::Process serve({mapfw::test::mapfw_binary(), "serve", "--db", (dir / "coordinator.sqlite").string(), "--port",
                              "0", "--metrics-port", "0", "--token-file", token_file},
                             (dir / "serve.log").string());
  const auto port = serve.wait_for("listening on 127\\.0\\.0\\.1:([0-9]+)");
  ASSERT_TRUE(port) << serve.output();
  const std::string address = "127.0.0.1:" + *port;
  std::vector<std::unique_ptr<mapfw::test::Process>> workers;
  for (const char* name : {"w1", "w2"})
    workers.push_back(std::make_unique<mapfw::test::Process>(
        std::vector<std::string>{mapfw::test::mapfw_binary(), "work", "--coordinator", address, "--token-file", token_file,
                                 "--name", name, "--cache-dir", (dir / name).string()},
        (dir / (std::string(name) + ".log")).string()));

  mapfw::client::EvalJob job;
  job.family = "random";
  job.maps = mapfw::generate_family("random", 2, 5);
  job.agents = {6};
  job.seeds = {0, 1};
  job.solvers = {"mapfw-fast", "mapfw-slow2", "mapfw-think2+sample", "mapfw-fast+shield"};
  job.horizon = 12;
  job.shard_size = 2;
  mapfw::v1::JobSpec spec = mapfw::client::make_eval_spec(job);
  mapfw::client::Client client({address, "test-secret-token", {}, 15000});
  EXPECT_EQ(client.upload_model(model).sha256(), sha);
  for (auto& s : *spec.mutable_solvers()) s.set_model_hash(sha);
  const int64_t id = client.submit(spec).job_id();
  mapfw::v1::JobStatus status;
  for (int waited = 0; waited < 300000; waited += 100) {  // bounded: a hung job fails the test, not CI
    status = client.get(id);
    if (mapfw::client::job_finished(status.state())) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_EQ(status.state(), mapfw::v1::DONE) << status.DebugString() << workers[0]->output() << workers[1]->output();
  const auto rows = client.results(id);
  ASSERT_EQ(rows.size(), 16u);

  std::map<Key, std::string> got, expected;
  for (const auto& r : rows) {
    EXPECT_EQ(r.model_hash(), sha) << r.solver();
    got[{r.solver(), r.map_name(), r.agents(), r.seed()}] =
        metrics_text(r.csr(), r.isr(), r.soc(), r.makespan(), r.steps());
  }
  // What a worker fetched lies in its cache under the hash it was checked against.
  int fetched = 0;
  for (const char* name : {"w1", "w2"}) {
    const fs::path cached = dir / name / "models" / sha;
    if (!fs::exists(cached)) continue;
    ++fetched;
    EXPECT_EQ(mapfw::test::read_file_bytes(cached), mapfw::test::read_file_bytes(model)) << cached;
  }
  EXPECT_GE(fetched, 1);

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

// A damaged file in the worker's model cache, under the right hash's name (a
// truncated copy, a full disk): the worker must notice, fetch the model again
// and run the job with the real weights instead of failing or using garbage.
TEST(ModelServiceEval, AWorkerRefetchesACachedModelThatDoesNotMatchItsHash) {
  const fs::path dir = mapfw::test::scratch_dir("model-cache-damaged");
  const std::string token_file = mapfw::test::write_token(dir);
  const std::string model = (dir / "tiny.mapfw").string();
  mapfw::model::Weights weights = mapfw::model::random_weights(mapfw::model::ModelConfig::preset("tiny"), 22);
  mapfw::model::write_weights(model, weights);
  const std::string sha = mapfw::service::sha256_file(model);
  const fs::path cached = dir / "w1" / "models" / sha;
  fs::create_directories(cached.parent_path());
  {
    const std::string bytes = mapfw::test::read_file_bytes(model);
    std::ofstream out(cached, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));  // truncated
  }
  ASSERT_NE(mapfw::service::sha256_file(cached.string()), sha);

  mapfw::test::Process serve({mapfw::test::mapfw_binary(), "serve", "--db", (dir / "coordinator.sqlite").string(), "--port",
                              "0", "--metrics-port", "0", "--token-file", token_file},
                             (dir / "serve.log").string());
  const auto port = serve.wait_for("listening on 127\\.0\\.0\\.1:([0-9]+)");
  ASSERT_TRUE(port) << serve.output();
  const std::string address = "127.0.0.1:" + *port;
  mapfw::test::Process worker({mapfw::test::mapfw_binary(), "work", "--coordinator", address, "--token-file", token_file,
                               "--name", "w1", "--cache-dir", (dir / "w1").string()},
                              (dir / "w1.log").string());

  mapfw::client::EvalJob job;
  job.family = "random";
  job.maps = mapfw::generate_family("random", 1, 7);
  job.agents = {4};
  job.seeds = {0};
  job.solvers = {"mapfw-fast"};
  job.horizon = 8;
  mapfw::v1::JobSpec spec = mapfw::client::make_eval_spec(job);
  mapfw::client::Client client({address, "test-secret-token", {}, 15000});
  client.upload_model(model);
  for (auto& s : *spec.mutable_solvers()) s.set_model_hash(sha);
  const int64_t id = client.submit(spec).job_id();
  mapfw::v1::JobStatus status;
  for (int waited = 0; waited < 300000; waited += 100) {  // bounded: a hung job fails the test, not CI
    status = client.get(id);
    if (mapfw::client::job_finished(status.state())) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_EQ(status.state(), mapfw::v1::DONE) << status.DebugString() << worker.output();
  const auto rows = client.results(id);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].model_hash(), sha);
  mapfw::eval::EvalConfig config;  // the row must come from the real weights, not the damaged file
  config.maps = job.maps;
  config.agents = job.agents;
  config.seeds = job.seeds;
  config.sim.max_steps = job.horizon;
  config.solver = "mapfw-fast";
  config.options.model_path = model;
  const auto expected = mapfw::eval::run_eval(config);
  ASSERT_EQ(expected.size(), 1u);
  EXPECT_EQ(metrics_text(rows[0].csr(), rows[0].isr(), rows[0].soc(), rows[0].makespan(), rows[0].steps()),
            metrics_text(expected[0].metrics.csr, expected[0].metrics.isr, expected[0].metrics.soc,
                         expected[0].metrics.makespan, expected[0].metrics.steps));
  EXPECT_EQ(mapfw::test::read_file_bytes(cached), mapfw::test::read_file_bytes(model)) << "the damaged cache file was not replaced";
  EXPECT_NE(worker.output().find("fetching it again"), std::string::npos) << worker.output();
}

}  // namespace
