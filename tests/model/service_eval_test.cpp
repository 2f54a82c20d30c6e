// A MAPF-World eval job through the service on loopback, as users run it:
// `mapfw serve`, two `mapfw work` processes with their own model caches, the
// weight file uploaded to the coordinator and the job submitted with its
// sha256; the workers fetch the model by that hash, run the episodes and
// stream the rows back. The rows must equal `eval::run_eval` in this process
// with the same weight file, episode for episode, for every mode.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <tuple>
#include <utility>

#include "mapfw/client/client.hpp"
#include "mapfw/client/eval_job.hpp"
#include "mapfw/core/generators.hpp"
#include "mapfw/eval/runner.hpp"
#include "mapfw/model/weights.hpp"
#include "mapfw/core/sha256.hpp"
#include "cli_runner.hpp"
#include "eventually.hpp"
#include "process.hpp"
#include "test_files.hpp"

namespace {

namespace fs = std::filesystem;
using Key = std::tuple<std::string, std::string, int, uint64_t>;  // solver, map, agents, seed

std::string metrics_text(double csr, double isr, long soc, int makespan, int steps) {
  std::ostringstream s;
  s << "csr " << csr << " isr " << isr << " soc " << soc << " makespan " << makespan << " steps " << steps;
  return s.str();
}

// How long a model job may run before the test counts it as hung: above the default hang
// guard, since every episode runs the model (slow in a sanitizer build).
constexpr std::chrono::milliseconds kJobHangGuard = std::chrono::minutes(5);

// A random-weights tiny model written into `dir`: sha, the file's SHA-256 the service
// stores and fetches it by; name, its content SHA-256 every row names it by.
struct ModelFile {
  std::string path, sha, name;
};
ModelFile write_random_model(const fs::path& dir, uint64_t seed) {
  const std::string path = (dir / "tiny.mapfw").string();
  mapfw::model::Weights weights = mapfw::model::random_weights(mapfw::model::ModelConfig::preset("tiny"), seed);
  mapfw::model::write_weights(path, weights);
  return {path, mapfw::sha256_file(path).sha256_hex, mapfw::model::content_sha256(mapfw::model::read_weights(path))};
}

std::unique_ptr<mapfw::test::Process> start_coordinator(const fs::path& dir, const std::string& token_file) {
  return std::make_unique<mapfw::test::Process>(
      std::vector<std::string>{mapfw::test::mapfw_binary(), "serve", "--db", (dir / "coordinator.sqlite").string(), "--port",
                               "0", "--metrics-port", "0", "--token-file", token_file},
      (dir / "serve.log").string());
}

// The coordinator's loopback address once it listens; empty if it never does.
std::string coordinator_address(mapfw::test::Process& serve) {
  const auto port = serve.wait_for("listening on 127\\.0\\.0\\.1:([0-9]+)");
  return port ? "127.0.0.1:" + *port : "";
}

// A worker with its own model cache in dir/NAME.
std::unique_ptr<mapfw::test::Process> start_worker(const fs::path& dir, const std::string& address,
                                                   const std::string& token_file, const std::string& name) {
  return std::make_unique<mapfw::test::Process>(
      std::vector<std::string>{mapfw::test::mapfw_binary(), "work", "--coordinator", address, "--token-file", token_file,
                               "--name", name, "--cache-dir", (dir / name).string()},
      (dir / (name + ".log")).string());
}

// Uploads the model, submits `job` with its hash on every solver and waits
// (bounded: a hung job fails the test, not CI) until the job has finished.
std::pair<int64_t, mapfw::v1::JobStatus> run_model_job(mapfw::client::Client& client, const mapfw::client::EvalJob& job,
                                                       const ModelFile& model) {
  mapfw::v1::JobSpec spec = mapfw::client::make_eval_spec(job);
  EXPECT_EQ(client.upload_model(model.path).sha256(), model.sha);
  for (auto& s : *spec.mutable_solvers()) s.set_model_hash(model.sha);
  const int64_t id = client.submit(spec).job_id();
  mapfw::v1::JobStatus status;
  mapfw::test::eventually(
      [&] {
        status = client.get(id);
        return mapfw::client::job_finished(status.state());
      },
      kJobHangGuard, std::chrono::milliseconds(100));
  return {id, status};
}

// The service's rows by episode; every row must name the model by its hash.
std::map<Key, std::string> rows_by_episode(const std::vector<mapfw::v1::EpisodeRow>& rows, const std::string& sha) {
  std::map<Key, std::string> got;
  for (const auto& r : rows) {
    EXPECT_EQ(r.model_hash(), sha) << r.solver();
    got[{r.solver(), r.map_name(), r.agents(), r.seed()}] = metrics_text(r.csr(), r.isr(), r.soc(), r.makespan(), r.steps());
  }
  return got;
}

// The same episodes run by eval::run_eval in this process with the model file;
// every record must name the model as the service does, by the file's SHA-256.
std::map<Key, std::string> in_process_by_episode(const mapfw::client::EvalJob& job, const ModelFile& model,
                                                 mapfw::model::Precision precision = mapfw::model::Precision::Fp32) {
  std::map<Key, std::string> expected;
  for (const std::string& solver : job.solvers) {
    mapfw::eval::EvalConfig config;
    config.maps = job.maps;
    config.agents = job.agents;
    config.seeds = job.seeds;
    config.sim.max_steps = job.horizon;
    config.solver = solver;
    config.options.model_path = model.path;
    config.options.precision = precision;
    for (const auto& r : mapfw::eval::run_eval(config)) {
      EXPECT_EQ(r.error, "");
      EXPECT_EQ(r.precision, mapfw::model::precision_name(precision)) << r.solver;
      EXPECT_EQ(r.model_hash, model.name) << r.solver;
      expected[{r.solver, r.map_name, r.agents, r.seed}] =
          metrics_text(r.metrics.csr, r.metrics.isr, r.metrics.soc, r.metrics.makespan, r.metrics.steps);
    }
  }
  return expected;
}

TEST(ModelServiceEval, WorkersFetchTheModelByHashAndMatchTheInProcessEval) {
  const fs::path dir = mapfw::test::scratch_dir("model-service-eval");
  const std::string token_file = mapfw::test::write_token(dir);
  const ModelFile model = write_random_model(dir, 21);

  const auto serve = start_coordinator(dir, token_file);
  const std::string address = coordinator_address(*serve);
  ASSERT_FALSE(address.empty()) << serve->output();
  std::vector<std::unique_ptr<mapfw::test::Process>> workers;
  for (const char* name : {"w1", "w2"}) workers.push_back(start_worker(dir, address, token_file, name));

  mapfw::client::EvalJob job;
  job.family = "random";
  job.maps = mapfw::generate_family("random", 2, 5);
  job.agents = {6};
  job.seeds = {0, 1};
  job.solvers = {"mapfw-fast", "mapfw-slow2", "mapfw-think2+sample", "mapfw-fast+shield"};
  job.horizon = 12;
  job.shard_size = 2;
  mapfw::client::Client client({address, "test-secret-token", {}, 15000});
  const auto [id, status] = run_model_job(client, job, model);
  ASSERT_EQ(status.state(), mapfw::v1::DONE) << status.DebugString() << workers[0]->output() << workers[1]->output();
  const auto rows = client.results(id);
  ASSERT_EQ(rows.size(), 16u);
  const auto got = rows_by_episode(rows, model.name);

  // What a worker fetched lies in its cache under the hash it was checked against.
  int fetched = 0;
  for (const char* name : {"w1", "w2"}) {
    const fs::path cached = dir / name / "models" / model.sha;
    if (!fs::exists(cached)) continue;
    ++fetched;
    EXPECT_EQ(mapfw::test::read_file_bytes(cached), mapfw::test::read_file_bytes(model.path)) << cached;
  }
  EXPECT_GE(fetched, 1);

  EXPECT_EQ(got, in_process_by_episode(job, model));
}

// A job's precision (JobSpec.precision): the workers run its model solvers in bf16, and
// their rows are the in-process bf16 evaluation's, which on these episodes differs from
// fp32 (sampled actions follow the logits' last bits), so fp32 rows would not pass.
TEST(ModelServiceEval, ABf16JobRunsInBf16OnTheWorkers) {
  if (!mapfw::model::cpu_supports(mapfw::model::Precision::Bf16)) GTEST_SKIP() << "this CPU has no AVX512_BF16";
  const fs::path dir = mapfw::test::scratch_dir("model-service-bf16");
  const std::string token_file = mapfw::test::write_token(dir);
  // The committed checkpoint: an untrained network fails every episode alike in any precision.
  const std::string path = std::string(MAPFW_SOURCE_DIR) + "/models/tiny/model.mfw";
  const ModelFile model{path, mapfw::sha256_file(path).sha256_hex, mapfw::model::content_sha256(mapfw::model::read_weights(path))};
  const auto serve = start_coordinator(dir, token_file);
  const std::string address = coordinator_address(*serve);
  ASSERT_FALSE(address.empty()) << serve->output();
  const auto worker = start_worker(dir, address, token_file, "w1");
  mapfw::client::EvalJob job;
  job.family = "random";
  job.maps = mapfw::generate_family("random", 2, 3);
  job.agents = {16};
  job.seeds = {0, 1, 2};
  job.solvers = {"mapfw-fast+sample", "mapfw-slow2"};
  job.horizon = 64;
  job.precision = "bf16";
  mapfw::client::Client client({address, "test-secret-token", {}, 15000});
  const auto [id, status] = run_model_job(client, job, model);
  ASSERT_EQ(status.state(), mapfw::v1::DONE) << status.DebugString() << worker->output();
  const auto got = rows_by_episode(client.results(id), model.name);
  EXPECT_EQ(got, in_process_by_episode(job, model, mapfw::model::Precision::Bf16));
  EXPECT_NE(got, in_process_by_episode(job, model)) << "bf16 and fp32 agree on every episode: the check shows nothing";

  // A precision the spec does not know is refused naming the field.
  mapfw::v1::JobSpec bad = mapfw::client::make_eval_spec(job);
  for (auto& s : *bad.mutable_solvers()) s.set_model_hash(model.sha);
  bad.set_precision("fp16");
  try {
    client.submit(bad);
    ADD_FAILURE() << "precision fp16 was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("precision"), std::string::npos) << e.what();
  }
}

// A damaged file in the worker's model cache, under the right hash's name (a
// truncated copy, a full disk): the worker must notice, fetch the model again
// and run the job with the real weights instead of failing or using garbage.
TEST(ModelServiceEval, AWorkerRefetchesACachedModelThatDoesNotMatchItsHash) {
  const fs::path dir = mapfw::test::scratch_dir("model-cache-damaged");
  const std::string token_file = mapfw::test::write_token(dir);
  const ModelFile model = write_random_model(dir, 22);
  const fs::path cached = dir / "w1" / "models" / model.sha;
  fs::create_directories(cached.parent_path());
  const std::string bytes = mapfw::test::read_file_bytes(model.path);
  mapfw::test::write_file_bytes(cached, bytes.substr(0, bytes.size() / 2));  // truncated
  ASSERT_NE(mapfw::sha256_file(cached.string()).sha256_hex, model.sha);

  const auto serve = start_coordinator(dir, token_file);
  const std::string address = coordinator_address(*serve);
  ASSERT_FALSE(address.empty()) << serve->output();
  const auto worker = start_worker(dir, address, token_file, "w1");

  mapfw::client::EvalJob job;
  job.family = "random";
  job.maps = mapfw::generate_family("random", 1, 7);
  job.agents = {4};
  job.seeds = {0};
  job.solvers = {"mapfw-fast"};
  job.horizon = 8;
  mapfw::client::Client client({address, "test-secret-token", {}, 15000});
  const auto [id, status] = run_model_job(client, job, model);
  ASSERT_EQ(status.state(), mapfw::v1::DONE) << status.DebugString() << worker->output();
  const auto rows = client.results(id);
  ASSERT_EQ(rows.size(), 1u);
  // The row must come from the real weights, not the damaged file.
  EXPECT_EQ(rows_by_episode(rows, model.name), in_process_by_episode(job, model));
  EXPECT_EQ(mapfw::test::read_file_bytes(cached), bytes) << "the damaged cache file was not replaced";
  EXPECT_NE(worker->output().find("fetching it again"), std::string::npos) << worker->output();
}

// A job mixing our own model and an imported MAPF-GPT checkpoint (a fast-only
// model), each solver naming its model by hash: the workers run both, every row
// names the model it ran, and each model's rows equal its in-process eval. A mode
// that needs the world head on the imported model is refused at submission.
TEST(ModelServiceEval, AMixedJobOfOurModelAndAnImportedCheckpointRunsThroughWorkers) {
  const fs::path dir = mapfw::test::scratch_dir("model-service-mixed");
  const std::string token_file = mapfw::test::write_token(dir);
  const ModelFile ours = write_random_model(dir, 23);
  // The imported model: a MAPF-GPT checkpoint (as `model export` writes it, from
  // another random network) brought in by `mapfw model import`.
  const std::string gpt = (dir / "gpt.mapfw").string(), ckpt = (dir / "gpt.pt").string(),
                    imported_path = (dir / "imported.mfw").string();
  {
    mapfw::model::Weights w = mapfw::model::random_weights(mapfw::model::ModelConfig::tiny().fast_only(), 24);
    mapfw::model::write_weights(gpt, w);
  }
  auto r = mapfw::test::run_mapfw("model export --to mapf-gpt " + gpt + " --out " + ckpt);
  ASSERT_EQ(r.code, 0) << r.out;
  r = mapfw::test::run_mapfw("model import --from mapf-gpt " + ckpt + " --out " + imported_path + " --name gpt-tiny");
  ASSERT_EQ(r.code, 0) << r.out;
  const ModelFile imported{imported_path, mapfw::sha256_file(imported_path).sha256_hex,
                           mapfw::model::content_sha256(mapfw::model::read_weights(imported_path))};
  EXPECT_NE(r.out.find("model " + imported.name + " (file sha256 " + imported.sha + ")"), std::string::npos) << r.out;

  const auto serve = start_coordinator(dir, token_file);
  const std::string address = coordinator_address(*serve);
  ASSERT_FALSE(address.empty()) << serve->output();
  std::vector<std::unique_ptr<mapfw::test::Process>> workers;
  for (const char* name : {"w1", "w2"}) workers.push_back(start_worker(dir, address, token_file, name));
  mapfw::client::Client client({address, "test-secret-token", {}, 15000});

  mapfw::client::EvalJob job;
  job.family = "random";
  job.maps = mapfw::generate_family("random", 2, 9);
  job.agents = {6};
  job.seeds = {0, 1};
  job.solvers = {"mapfw-fast", "mapfw-slow2", "mapfw-fast", "mapfw-fast+shield"};
  job.horizon = 12;
  job.shard_size = 2;
  mapfw::v1::JobSpec spec = mapfw::client::make_eval_spec(job);
  ASSERT_EQ(client.upload_model(ours.path).sha256(), ours.sha);
  ASSERT_EQ(client.upload_model(imported.path).sha256(), imported.sha);
  const std::string hashes[] = {ours.sha, ours.sha, imported.sha, imported.sha};
  for (int i = 0; i < spec.solvers_size(); ++i) spec.mutable_solvers(i)->set_model_hash(hashes[i]);

  // Slow on the model without a world head: refused before anything is queued.
  mapfw::v1::JobSpec bad = spec;
  bad.mutable_solvers(1)->set_model_hash(imported.sha);
  try {
    client.submit(bad);
    ADD_FAILURE() << "a Slow solver on a fast-only model was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("has no world head"), std::string::npos) << e.what();
  }

  const int64_t id = client.submit(spec).job_id();
  mapfw::v1::JobStatus status;
  mapfw::test::eventually(
      [&] {
        status = client.get(id);
        return mapfw::client::job_finished(status.state());
      },
      kJobHangGuard, std::chrono::milliseconds(100));
  ASSERT_EQ(status.state(), mapfw::v1::DONE) << status.DebugString() << workers[0]->output() << workers[1]->output();
  const auto rows = client.results(id);
  ASSERT_EQ(rows.size(), 16u);
  std::vector<mapfw::v1::EpisodeRow> ours_rows, imported_rows;
  for (const auto& row : rows) (row.model_hash() == ours.name ? ours_rows : imported_rows).push_back(row);
  ASSERT_EQ(ours_rows.size(), 8u);
  ASSERT_EQ(imported_rows.size(), 8u);
  mapfw::client::EvalJob ours_job = job, imported_job = job;
  ours_job.solvers = {"mapfw-fast", "mapfw-slow2"};
  imported_job.solvers = {"mapfw-fast", "mapfw-fast+shield"};
  EXPECT_EQ(rows_by_episode(ours_rows, ours.name), in_process_by_episode(ours_job, ours));
  EXPECT_EQ(rows_by_episode(imported_rows, imported.name), in_process_by_episode(imported_job, imported));
}

}  // namespace
