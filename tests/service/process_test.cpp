// The service as users run it: `mapfw serve`, `mapfw work`, `mapfw submit /
// watch / status / results` as real processes over loopback, and the faults a
// deployment meets: a worker SIGKILLed holding a lease, the coordinator SIGKILLed
// mid-job and restarted, SIGTERM giving a lease back, missing tokens, bad specs.
// Every run ends with every episode stored exactly once.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <fstream>
#include <map>
#include <tuple>
#include <set>
#include <thread>

#include "mapfw/client/client.hpp"
#include "mapfw/client/eval_job.hpp"
#include "mapfw/embedded/embedded.hpp"
#include "mapfw/core/generators.hpp"
#include "mapfw/eval/runner.hpp"
#include "mapfw/storage/store.hpp"
#include "mapfw/worker/shard_runner.hpp"
#include "eventually.hpp"
#include "process.hpp"
#include "service_test_util.hpp"

namespace {

namespace v1 = mapfw::v1;
using mapfw::test::Process;
using namespace std::chrono_literals;

class Service : public ::testing::Test {
 protected:
  void SetUp() override {
    unsetenv("MAPFW_TOKEN");
    dir_ = mapfw::test::scratch_dir(std::string("proc-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    token_file_ = mapfw::test::write_token(dir_);
    db_ = (dir_ / "coordinator.sqlite").string();
  }

  // Starts `mapfw serve` (port 0 picks one the first time; a restart reuses it).
  std::unique_ptr<Process> serve(int lease_ms, const std::string& log = "serve.log") {
    auto p = std::make_unique<Process>(
        std::vector<std::string>{mapfw::test::mapfw_binary(), "serve", "--db", db_, "--port", std::to_string(port_),
                                 "--metrics-port", "0", "--token-file", token_file_, "--lease-ms", std::to_string(lease_ms),
                                 "--heartbeat-ms", std::to_string(std::max(50, lease_ms / 5))},
        (dir_ / log).string());
    const auto port = p->wait_for("listening on 127\\.0\\.0\\.1:([0-9]+)");
    EXPECT_TRUE(port) << p->output();
    if (port) port_ = std::stoi(*port);
    const auto metrics = p->wait_for("metrics on http://127\\.0\\.0\\.1:([0-9]+)");
    if (metrics) metrics_port_ = std::stoi(*metrics);
    return p;
  }

  std::unique_ptr<Process> work(const std::string& name, int pause_ms = 0, const std::string& token_file = "") {
    std::vector<std::string> args{mapfw::test::mapfw_binary(), "work", "--coordinator", address(), "--token-file",
                                  token_file.empty() ? token_file_ : token_file, "--name", name};
    if (pause_ms > 0) {
      args.push_back("--pause-ms");
      args.push_back(std::to_string(pause_ms));
    }
    return std::make_unique<Process>(args, (dir_ / (name + ".log")).string());
  }

  std::pair<int, std::string> cli(std::vector<std::string> args, const std::string& log) {
    std::vector<std::string> full{mapfw::test::mapfw_binary()};
    full.insert(full.end(), args.begin(), args.end());
    return mapfw::test::run_command(full, dir_ / log);
  }

  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  mapfw::client::Client client() { return mapfw::client::Client({address(), "test-secret-token", {}, 10000}); }

  // Polls (bounded) until `pred(status)` holds; returns the last status.
  v1::JobStatus wait_job(int64_t job, const std::function<bool(const v1::JobStatus&)>& pred) {
    v1::JobStatus s;
    mapfw::test::eventually(
        [&] {
          try {
            s = client().get(job);
            return pred(s);
          } catch (const mapfw::client::RpcError&) {
            return false;  // coordinator restarting
          }
        },
        mapfw::test::kHangGuard, 50ms);
    return s;
  }

  // Every episode of the job exactly once, equal to the in-process run.
  void expect_complete_and_exact(int64_t job, const v1::JobSpec& spec) {
    const auto rows = client().results(job);
    std::set<int64_t> indices;
    for (const auto& r : rows) indices.insert(r.episode_index());
    const auto expected = mapfw::worker::run_eval_job(spec);
    EXPECT_EQ(rows.size(), expected.size());
    EXPECT_EQ(indices.size(), expected.size());
    EXPECT_EQ(mapfw::test::outcomes(rows), mapfw::test::outcomes(expected));
  }

  std::filesystem::path dir_;
  std::string token_file_, db_;
  int port_ = 0, metrics_port_ = 0;
};

TEST_F(Service, ThreeWorkerProcessesMatchTheInProcessEvaluation) {
  auto server = serve(5000);
  std::vector<std::unique_ptr<Process>> workers;
  for (int i = 0; i < 3; ++i) workers.push_back(work("w" + std::to_string(i)));
  // All three registered before the job exists (on a loaded machine one worker
  // could otherwise finish the whole job before the others have started).
  const bool all_registered = mapfw::test::eventually(
      [&] { return mapfw::test::http_get(metrics_port_).find("mapfw_workers_live 3") != std::string::npos; },
      mapfw::test::kHangGuard, 50ms);
  ASSERT_TRUE(all_registered) << workers[0]->output() << workers[1]->output() << workers[2]->output();
  // 8 maps x 3 agent counts x 9 seeds = 216 episodes in 22 shards.
  auto [rc, out] = cli({"submit", "--coordinator", address(), "--token-file", token_file_, "--family", "random", "--count",
                        "8", "--agents", "8,16,24", "--seeds", "0-8", "--horizon", "64", "--solver", mapfw::test::stepwise_solver(),
                        "--shard-size", "10", "--json"},
                       "submit.log");
  ASSERT_EQ(rc, 0) << out;
  const auto reply = nlohmann::json::parse(out.substr(out.find('{')));
  const int64_t job = reply["job_id"];
  EXPECT_EQ(reply["episodes"], 216);
  auto [watch_rc, watch_out] = cli({"watch", std::to_string(job), "--coordinator", address(), "--token-file", token_file_},
                                   "watch.log");
  EXPECT_EQ(watch_rc, 0) << watch_out;
  EXPECT_NE(watch_out.find("episodes 216/216"), std::string::npos) << watch_out;

  auto [json_rc, json_out] = cli({"results", std::to_string(job), "--format", "json", "--coordinator", address(),
                                  "--token-file", token_file_},
                                 "results.json");
  ASSERT_EQ(json_rc, 0);
  const auto rows = nlohmann::json::parse(json_out.substr(json_out.find('['), json_out.rfind(']') - json_out.find('[') + 1));
  EXPECT_EQ(rows.size(), 216u);
  auto [table_rc, table] = cli({"results", std::to_string(job), "--coordinator", address(), "--token-file", token_file_},
                               "results.table");
  EXPECT_EQ(table_rc, 0);
  EXPECT_NE(table.find("random  " + mapfw::test::stepwise_solver()), std::string::npos) << table;

  v1::JobSpec spec = mapfw::test::generated_job("random", 8, {8, 16, 24}, 9, {mapfw::test::stepwise_solver()}, 10);
  expect_complete_and_exact(job, spec);
  // Every worker took part, and the dashboard's metrics are there.
  const std::string metrics = mapfw::test::http_get(metrics_port_);
  EXPECT_NE(metrics.find("mapfw_workers_live 3"), std::string::npos) << metrics;
  EXPECT_NE(metrics.find("mapfw_success_rate{mapfw_job=\"" + std::to_string(job) + "\",family=\"random\",solver=\"" + mapfw::test::stepwise_solver() + "\",model=\"none\",agents=\"8\",instance_scheme=\"pogema-numpy\"}"),
            std::string::npos);
  for (auto& w : workers) w->signal(SIGTERM);
  for (auto& w : workers) EXPECT_EQ(w->wait(), 0) << w->output();
}

TEST_F(Service, WorkerKilledWhileHoldingALeaseIsRedoneElsewhere) {
  // Leases long enough that a loaded machine's late heartbeat does not expire the
  // rescuer's lease too; the test waits for the doomed worker's lease to run out.
  auto server = serve(3000);
  auto slow = work("doomed", 40);
  const auto spec = mapfw::test::generated_job("random", 2, {8}, 10, {mapfw::test::stepwise_solver()}, 10);  // 20 episodes, 2 shards
  const int64_t job = client().submit(spec).job_id();
  const auto held = wait_job(job, [](const v1::JobStatus& s) { return s.shards_leased() > 0; });
  ASSERT_GT(held.shards_leased(), 0);
  slow->kill_now();  // SIGKILL mid-shard: no give-back, no result
  auto rescuer = work("rescuer");
  const auto done = wait_job(job, [](const v1::JobStatus& s) { return mapfw::client::job_finished(s.state()); });
  ASSERT_EQ(done.state(), v1::DONE) << done.DebugString() << rescuer->output() << server->output();
  bool expired = false;
  for (const auto& e : done.errors()) expired |= e.find("lease expired") != std::string::npos;
  EXPECT_TRUE(expired) << "the killed worker's lease should have expired";
  expect_complete_and_exact(job, spec);
}

TEST_F(Service, CoordinatorKilledMidJobRestartsOnTheSameFileLosingAndRepeatingNothing) {
  auto server = serve(1500);
  std::vector<std::unique_ptr<Process>> workers;
  for (int i = 0; i < 2; ++i) workers.push_back(work("w" + std::to_string(i), 25));
  const auto spec = mapfw::test::generated_job("mazes", 4, {4, 8}, 6, {mapfw::test::stepwise_solver()}, 4);  // 48 episodes, 12 shards
  const int64_t job = client().submit(spec).job_id();
  const auto partial = wait_job(job, [](const v1::JobStatus& s) { return s.shards_completed() >= 2; });
  ASSERT_LT(partial.shards_completed(), partial.shards_total()) << "job finished before the kill";
  server->kill_now();
  std::this_thread::sleep_for(300ms);
  server = serve(1500, "serve-restarted.log");
  const auto done = wait_job(job, [](const v1::JobStatus& s) { return mapfw::client::job_finished(s.state()); });
  ASSERT_EQ(done.state(), v1::DONE) << server->output();
  expect_complete_and_exact(job, spec);
  for (auto& w : workers) w->signal(SIGTERM);
  for (auto& w : workers) EXPECT_EQ(w->wait(), 0) << w->output();
}

TEST_F(Service, SigtermGivesTheLeaseBackAtOnce) {
  auto server = serve(30000);  // long leases: only the give-back can free the shard quickly
  // 300 ms after each of the shard's 10 episodes: SIGTERM lands mid-shard even when polling the
  // job's status is slow on a loaded machine (with 50 ms the shard was sometimes done first).
  auto worker = work("leaving", 300);
  const auto spec = mapfw::test::generated_job("random", 1, {8}, 10, {mapfw::test::stepwise_solver()}, 10);
  const int64_t job = client().submit(spec).job_id();
  ASSERT_GT(wait_job(job, [](const v1::JobStatus& s) { return s.shards_leased() > 0; }).shards_leased(), 0);
  worker->signal(SIGTERM);
  EXPECT_EQ(worker->wait(), 0) << worker->output();
  EXPECT_NE(worker->output().find("1 given back"), std::string::npos) << worker->output();
  const auto s = client().get(job);
  EXPECT_EQ(s.shards_leased(), 0);
  EXPECT_EQ(s.shards_pending(), 1);
  auto next = work("next");
  const auto done = wait_job(job, [](const v1::JobStatus& st) { return mapfw::client::job_finished(st.state()); });
  EXPECT_EQ(done.state(), v1::DONE);
  expect_complete_and_exact(job, spec);
}

TEST_F(Service, WorkerAndClientWithoutTheTokenAreRefused) {
  auto server = serve(5000);
  const auto wrong = dir_ / "wrong-token";
  std::ofstream(wrong) << "not-the-token\n";
  auto intruder = work("intruder", 0, wrong.string());
  EXPECT_EQ(intruder->wait(), 4) << intruder->output();
  EXPECT_NE(intruder->output().find("missing or wrong bearer token"), std::string::npos) << intruder->output();
  auto [rc, out] = cli({"status", "--coordinator", address(), "--token-file", wrong.string()}, "status-wrong.log");
  EXPECT_EQ(rc, 4) << out;
  auto [rc2, out2] = cli({"status", "--coordinator", address()}, "status-none.log");  // no file, no $MAPFW_TOKEN
  EXPECT_EQ(rc2, 4) << out2;
  EXPECT_NE(out2.find("no token"), std::string::npos) << out2;
  auto [rc3, out3] = cli({"status", "--coordinator", address(), "--token-file", token_file_}, "status-ok.log");
  EXPECT_EQ(rc3, 0) << out3;
  const std::string metrics = mapfw::test::http_get(metrics_port_);
  EXPECT_NE(metrics.find("mapfw_unauthenticated_calls 2"), std::string::npos) << metrics;
}

TEST_F(Service, SubmitWithABadFieldExitsSixNamingIt) {
  auto server = serve(5000);
  // A field the command line lets through (its own bounds refuse e.g. --agents 8,0 with exit 2,
  // tests/app/cli_bounds_test.cpp) and the coordinator's validation refuses.
  auto [rc, out] = cli({"submit", "--coordinator", address(), "--token-file", token_file_, "--family", "random",
                        "--agents", "8", "--time-limit-ms", "99999999", "--solver", mapfw::test::stepwise_solver()},
                       "submit-bad.log");
  EXPECT_EQ(rc, 6) << out;
  EXPECT_NE(out.find("time_limit_ms"), std::string::npos) << out;
  auto [rc2, out2] = cli({"status", "999", "--coordinator", address(), "--token-file", token_file_}, "status-missing.log");
  EXPECT_EQ(rc2, 5) << out2;
}

// A --spec file that cannot be read, or is not a JobSpec, is bad input: exit 2 naming the
// file, before any connection. No coordinator listens on port 1 and the empty token file
// would fail with exit 4, so exit 2 shows that nothing was tried first.
TEST_F(Service, SubmitWithUnreadableFilesOrAMalformedSpecExitsTwoBeforeConnecting) {
  const std::vector<std::string> head{"submit", "--coordinator", "127.0.0.1:1", "--token-file", "/dev/null", "--spec"};
  auto submit = [&](const std::string& spec, const std::string& log) {
    std::vector<std::string> args = head;
    args.push_back(spec);
    return cli(args, log);
  };
  const std::string missing = (dir_ / "absent.json").string();
  auto [rc, out] = submit(missing, "submit-missing-spec.log");
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("--spec " + missing + ": cannot open"), std::string::npos) << out;

  auto [rc_dir, out_dir] = submit(dir_.string(), "submit-dir-spec.log");
  EXPECT_EQ(rc_dir, 2) << out_dir;
  EXPECT_NE(out_dir.find("--spec " + dir_.string() + ": is a directory"), std::string::npos) << out_dir;

  // A field the message does not have: the parser names it.
  const std::string unknown = (dir_ / "unknown-field.json").string();
  std::ofstream(unknown) << "{\n  \"kind\": \"EVAL\",\n  \"horizonn\": 64\n}\n";
  auto [rc_field, out_field] = submit(unknown, "submit-unknown-field.log");
  EXPECT_EQ(rc_field, 2) << out_field;
  EXPECT_NE(out_field.find(unknown + ": not a JobSpec"), std::string::npos) << out_field;
  EXPECT_NE(out_field.find("horizonn"), std::string::npos) << out_field;

  // A value of the wrong type: the parser names the field too.
  const std::string wrong = (dir_ / "wrong-type.json").string();
  std::ofstream(wrong) << "{\"kind\": \"EVAL\", \"horizon\": \"long\"}\n";
  auto [rc_type, out_type] = submit(wrong, "submit-wrong-type.log");
  EXPECT_EQ(rc_type, 2) << out_type;
  EXPECT_NE(out_type.find(wrong + ": not a JobSpec"), std::string::npos) << out_type;
  EXPECT_NE(out_type.find("horizon"), std::string::npos) << out_type;

  // Not JSON at all.
  const std::string broken = (dir_ / "broken.json").string();
  std::ofstream(broken) << "{\"kind\": \"EVAL\",,}\n";
  auto [rc_syntax, out_syntax] = submit(broken, "submit-broken.log");
  EXPECT_EQ(rc_syntax, 2) << out_syntax;
  EXPECT_NE(out_syntax.find(broken + ": not a JobSpec"), std::string::npos) << out_syntax;

  // The map and scenario files of a job built from flags are read the same way.
  const std::vector<std::string> flags{"submit", "--coordinator", "127.0.0.1:1", "--token-file", "/dev/null",
                                       "--solver", "pibt", "--agents", "4"};
  auto submit_flags = [&](std::vector<std::string> extra, const std::string& log) {
    std::vector<std::string> args = flags;
    args.insert(args.end(), extra.begin(), extra.end());
    return cli(args, log);
  };
  const std::string absent_map = (dir_ / "absent.map").string();
  auto [rc_map, out_map] = submit_flags({"--maps", absent_map}, "submit-missing-map.log");
  EXPECT_EQ(rc_map, 2) << out_map;
  EXPECT_NE(out_map.find("--maps " + absent_map + ": cannot open the map"), std::string::npos) << out_map;
  auto [rc_map_dir, out_map_dir] = submit_flags({"--maps", dir_.string()}, "submit-dir-map.log");
  EXPECT_EQ(rc_map_dir, 2) << out_map_dir;
  EXPECT_NE(out_map_dir.find("--maps " + dir_.string() + ": is a directory"), std::string::npos) << out_map_dir;
  const std::string map = (dir_ / "tiny.map").string();
  std::ofstream(map) << "type octile\nheight 2\nwidth 3\nmap\n...\n...\n";
  const std::string absent_scen = (dir_ / "absent.scen").string();
  auto [rc_scen, out_scen] = submit_flags({"--maps", map, "--scen", "tiny.map=" + absent_scen}, "submit-missing-scen.log");
  EXPECT_EQ(rc_scen, 2) << out_scen;
  EXPECT_NE(out_scen.find("--scen " + absent_scen + ": cannot open the scenario"), std::string::npos) << out_scen;
}

// What `mapfw eval --workers N` does: the eval command's maps and episodes as a
// job through the embedded service, against eval::run_eval in this process.
TEST_F(Service, EmbeddedEvalJobEqualsTheInProcessEval) {
  mapfw::client::EvalJob job;
  job.family = "mazes";
  job.maps = mapfw::generate_family("mazes", 3, 7);
  job.agents = {4, 12};
  job.seeds = {0, 1, 2};
  job.solvers = {mapfw::test::stepwise_solver()};
  job.horizon = 96;
  job.shard_size = 5;
  mapfw::embedded::EmbeddedOptions o;
  o.workers = 2;
  o.worker_program = mapfw::test::mapfw_binary();
  o.db_path = (dir_ / "embedded-eval.sqlite").string();
  const auto run = mapfw::embedded::run_embedded(mapfw::client::make_eval_spec(job), o);
  ASSERT_EQ(run.jobs.size(), 1u);
  const auto& result = run.jobs[0];
  ASSERT_EQ(result.rows.size(), 18u);

  mapfw::eval::EvalConfig config;
  config.maps = job.maps;
  config.agents = job.agents;
  config.seeds = job.seeds;
  config.sim.max_steps = job.horizon;
  config.solver = job.solvers[0];
  std::map<std::tuple<std::string, int, uint64_t>, std::string> expected, got;
  for (const auto& r : mapfw::eval::run_eval(config))
    expected[{r.map_name, r.agents, r.seed}] = std::to_string(r.metrics.csr) + " " + std::to_string(r.metrics.isr) + " " +
                                               std::to_string(r.metrics.soc) + " " + std::to_string(r.metrics.makespan) +
                                               " " + std::to_string(r.metrics.steps) + " " + mapfw::hash_hex(r.map_hash);
  for (const auto& r : result.rows)
    got[{r.map_name(), r.agents(), r.seed()}] = std::to_string(r.csr()) + " " + std::to_string(r.isr()) + " " +
                                                std::to_string(r.soc()) + " " + std::to_string(r.makespan()) + " " +
                                                std::to_string(r.steps()) + " " + r.map_hash();
  EXPECT_EQ(got, expected);
}

TEST_F(Service, EmbeddedModeRunsWorkerProcessesAndMatchesInProcess) {
  const auto spec = mapfw::test::generated_job("random", 3, {8, 16}, 4, {mapfw::test::stepwise_solver(), "greedy"}, 6);  // 48 episodes
  mapfw::embedded::EmbeddedOptions o;
  o.workers = 2;
  o.worker_program = mapfw::test::mapfw_binary();
  o.db_path = (dir_ / "embedded.sqlite").string();
  const auto run = mapfw::embedded::run_embedded(spec, o);
  ASSERT_EQ(run.jobs.size(), 1u);
  const auto& result = run.jobs[0];
  EXPECT_EQ(result.status.state(), v1::DONE);
  EXPECT_EQ(mapfw::test::outcomes(result.rows), mapfw::test::outcomes(mapfw::worker::run_eval_job(spec)));
}

}  // namespace

namespace {

// gRPC's SO_REUSEPORT let a second coordinator on a port in use "listen" too, and clients then
// alternated between two databases; the metrics port in use failed with CivetServer's
// "null context when constructing CivetServer". Both are refused, saying which port.
TEST_F(Service, ACoordinatorOnAPortInUseIsRefused) {
  auto first = serve(2000);
  ASSERT_GT(port_, 0);
  ASSERT_GT(metrics_port_, 0);
  const std::string other_db = (dir_ / "other.sqlite").string();
  auto [rc, out] = cli({"serve", "--db", other_db, "--port", std::to_string(port_), "--metrics-port", "0", "--token-file",
                        token_file_},
                       "second.log");
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("cannot listen on 127.0.0.1:" + std::to_string(port_) + " (is the port in use"), std::string::npos)
      << out;
  EXPECT_EQ(out.find("listening"), std::string::npos) << out;

  auto [mrc, mout] = cli({"serve", "--db", other_db, "--port", "0", "--metrics-port", std::to_string(metrics_port_),
                          "--token-file", token_file_},
                         "third.log");
  EXPECT_EQ(mrc, 1) << mout;
  EXPECT_NE(mout.find("cannot serve metrics on 127.0.0.1:" + std::to_string(metrics_port_) + " (is the port in use"),
            std::string::npos)
      << mout;
  EXPECT_EQ(mout.find("listening"), std::string::npos) << mout;
  // The first one still answers, from its own database.
  EXPECT_NO_THROW(client().list());
}

}  // namespace

namespace {

// An interrupted embedded run (Ctrl-C) used to leave its jobs queued in --db, and the next eval
// on that file ran them first without a word: now they are cancelled, their stored rows kept.
TEST_F(Service, AnInterruptedEmbeddedRunCancelsItsJobsAndKeepsTheirRows) {
  const auto spec = mapfw::test::generated_job("random", 4, {8, 16}, 25, {"greedy"}, 2);  // 200 episodes, 100 shards
  mapfw::embedded::EmbeddedOptions o;
  o.workers = 1;
  o.worker_program = mapfw::test::mapfw_binary();
  o.db_path = db_;
  int64_t done_seen = 0;
  o.progress = [&](const std::vector<v1::JobStatus>& s) { done_seen = s.at(0).episodes_done(); };
  o.interrupted = [&] { return done_seen > 0; };
  const auto run = mapfw::embedded::run_embedded(spec, o);
  EXPECT_TRUE(run.interrupted);
  ASSERT_EQ(run.jobs.size(), 1u);
  EXPECT_EQ(run.jobs[0].status.state(), v1::CANCELLED);
  EXPECT_GT(run.jobs[0].rows.size(), 0u);
  EXPECT_LT(run.jobs[0].rows.size(), 200u);
  {
    mapfw::storage::Store store(db_);
    for (const auto& job : store.list_jobs(100)) EXPECT_EQ(job.state(), v1::CANCELLED) << job.job_id();
  }
  // Every summary of it says it is partial, and how much of it is there.
  const std::string mark = "[cancelled: " + std::to_string(run.jobs[0].rows.size()) + " of 200 episodes stored";
  auto [rrc, report] = cli({"report", "--db", db_, "--out", (dir_ / "report").string()}, "report.log");
  EXPECT_EQ(rrc, 0) << report;
  EXPECT_NE(report.find("random " + mark), std::string::npos) << report;
  auto coordinator = serve(2000);
  for (const char* format : {"table", "csv", "json"}) {
    auto [rc, out] = cli({"results", "1", "--coordinator", address(), "--token-file", token_file_, "--summary", "--format",
                          format},
                         std::string("results-") + format + ".log");
    EXPECT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("random " + mark), std::string::npos) << format << ": " << out;
  }
}

// Two jobs of one family name with other specs (here: horizons) are two cells, never one.
TEST_F(Service, AReportOfTwoJobsWithOneFamilyNameKeepsThemApart) {
  mapfw::embedded::EmbeddedOptions o;
  o.workers = 1;
  o.worker_program = mapfw::test::mapfw_binary();
  o.db_path = db_;
  auto spec = mapfw::test::generated_job("random", 1, {4}, 2, {"greedy"}, 2);
  mapfw::embedded::run_embedded(spec, o);
  spec.set_horizon(16);
  mapfw::embedded::run_embedded(spec, o);
  auto [rc, out] = cli({"report", "--db", db_, "--out", (dir_ / "report").string()}, "report.log");
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("\nrandom (job 1)\n"), std::string::npos) << out;
  EXPECT_NE(out.find("\nrandom (job 2)\n"), std::string::npos) << out;
  auto [one_rc, one] = cli({"report", "--db", db_, "--job", "2", "--out", (dir_ / "report2").string()}, "report2.log");
  EXPECT_EQ(one_rc, 0) << one;
  EXPECT_NE(one.find("\nrandom\n"), std::string::npos) << one;  // one job: no label needed
}

// Jobs an earlier run left unfinished (one killed outright) are shown before the workers start.
TEST_F(Service, AnEmbeddedRunShowsTheUnfinishedJobsOfEarlierRuns) {
  int64_t leftover = 0;
  {
    auto coordinator = serve(2000);
    leftover = client().submit(mapfw::test::generated_job("random", 1, {4}, 2, {"greedy"}, 1)).job_id();
    coordinator->kill_now();  // the job stays queued in the file
  }
  mapfw::embedded::EmbeddedOptions o;
  o.workers = 1;
  o.worker_program = mapfw::test::mapfw_binary();
  o.db_path = db_;
  std::vector<int64_t> shown;
  o.earlier_jobs = [&](const std::vector<v1::JobStatus>& jobs) {
    for (const auto& j : jobs) shown.push_back(j.job_id());
  };
  const auto run = mapfw::embedded::run_embedded(mapfw::test::generated_job("random", 1, {4}, 2, {"greedy"}, 1), o);
  EXPECT_EQ(shown, std::vector<int64_t>{leftover});
  EXPECT_EQ(run.jobs.at(0).status.state(), v1::DONE);
}

// The same through the command, with a real SIGINT: exit 130, the jobs cancelled in --db.
TEST_F(Service, SigintToEvalWithWorkersCancelsItsJobs) {
  const std::string out = (dir_ / "r.jsonl").string();
  Process eval({mapfw::test::mapfw_binary(), "eval", "--family", "random", "--count", "4", "--agents", "8,16", "--seeds",
                "0-99", "--solver", "pibt", "--workers", "1", "--shard-size", "2", "--db", db_, "--out", out},
               (dir_ / "eval.log").string());
  ASSERT_TRUE(eval.wait_for("service [1-9][0-9]*/800")) << eval.output();
  eval.signal(SIGINT);
  EXPECT_EQ(eval.wait(), 130) << eval.output();
  EXPECT_NE(eval.output().find("cancelled at the interruption"), std::string::npos) << eval.output();
  mapfw::storage::Store store(db_);
  const auto jobs = store.list_jobs(100);
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0].state(), v1::CANCELLED);
}

}  // namespace

namespace {

// `submit --solver` is a comma list as in eval (it was "unknown solver 'pibt,greedy'"), with
// NAME:key=value parameters, and --max-steps is the horizon's name as in eval (--horizon kept).
TEST_F(Service, SubmitTakesEvalsSolverListAndHorizonName) {
  auto server = serve(5000);
  auto [rc, out] = cli({"submit", "--coordinator", address(), "--token-file", token_file_, "--family", "random", "--count",
                        "1", "--agents", "4", "--solver", "pibt,greedy", "--solver", "lacam:time_limit_ms=100",
                        "--max-steps", "48"},
                       "submit.log");
  ASSERT_EQ(rc, 0) << out;
  auto [old_rc, old_out] = cli({"submit", "--coordinator", address(), "--token-file", token_file_, "--family", "random",
                                "--count", "1", "--agents", "4", "--solver", "greedy", "--horizon", "40"},
                               "submit-old.log");
  ASSERT_EQ(old_rc, 0) << old_out;
  auto [bad_rc, bad_out] = cli({"submit", "--coordinator", address(), "--token-file", token_file_, "--family", "random",
                                "--agents", "4", "--solver", "time_limit_ms=100"},
                               "submit-bad.log");
  EXPECT_EQ(bad_rc, 2) << bad_out;
  EXPECT_NE(bad_out.find("a parameter without a solver"), std::string::npos) << bad_out;
  mapfw::storage::Store store(db_);
  const auto spec = store.job_spec(1);
  ASSERT_TRUE(spec);
  ASSERT_EQ(spec->solvers_size(), 3);
  EXPECT_EQ(spec->solvers(0).name(), "pibt");
  EXPECT_EQ(spec->solvers(1).name(), "greedy");
  EXPECT_EQ(spec->solvers(2).name(), "lacam");
  EXPECT_EQ(spec->horizon(), 48);
  EXPECT_EQ(store.job_spec(2)->horizon(), 40);
}

}  // namespace
