// `mapfw eval` through the service, as users run it: the same evaluation
// in-process, with --workers N (embedded coordinator + N `mapfw work`
// processes) and with --coordinator (a running `mapfw serve` and workers)
// prints the same tables and writes the same episodes (wall time aside), and
// `mapfw report --db` on the results database equals `mapfw report --results`
// on the in-process output.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <signal.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <thread>

#include "cli_runner.hpp"
#include "eventually.hpp"
#include "mapfw/model/weights.hpp"
#include "mapfw/storage/sqlite.hpp"
#include "process.hpp"
#include "service_test_util.hpp"

namespace {

using mapfw::test::Process;

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The episodes of an `--out` file, in file order, without wall time.
std::vector<nlohmann::json> episodes_without_wall(const std::filesystem::path& path) {
  std::vector<nlohmann::json> out;
  std::istringstream in(read_text(path));
  for (std::string line; std::getline(in, line);) {
    auto j = nlohmann::json::parse(line);
    j.erase("wall_ms");
    out.push_back(j);
  }
  return out;
}

// The lines of the per-family tables `mapfw eval` prints (headers and rows).
std::vector<std::string> table_lines(const std::string& output) {
  std::vector<std::string> out;
  std::istringstream in(output);
  for (std::string line; std::getline(in, line);)
    if (line.find("map(s) x") != std::string::npos || line.rfind("solver ", 0) == 0 || line.find("±") != std::string::npos)
      out.push_back(line);
  return out;
}

// A CSV with the named columns removed.
std::string without_columns(const std::string& csv, const std::vector<std::string>& drop) {
  std::istringstream in(csv);
  std::string line, out;
  std::vector<bool> keep;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream cs(line);
    for (std::string c; std::getline(cs, c, ',');) cells.push_back(c);
    if (keep.empty())
      for (const auto& c : cells) keep.push_back(std::find(drop.begin(), drop.end(), c) == drop.end());
    for (size_t i = 0; i < cells.size(); ++i)
      if (i >= keep.size() || keep[i]) out += cells[i] + ",";
    out += "\n";
  }
  return out;
}

class EvalThroughService : public ::testing::Test {
 protected:
  void SetUp() override {
    unsetenv("MAPFW_TOKEN");
    dir_ = mapfw::test::scratch_dir(std::string("eval-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    // Two families: the service runs one job per family.
    suite_ = (dir_ / "suite.yaml").string();
    std::ofstream(suite_) << "suite: two-families\n"
                             "horizon: 64\n"
                             "families:\n"
                             "  - name: random\n"
                             "    maps: {generator: random, count: 3, seed: 5}\n"
                             "    agents: [8, 16]\n"
                             "    seeds: {from: 0, to: 2}\n"
                             "  - name: mazes\n"
                             "    maps: {generator: mazes, count: 2, seed: 1}\n"
                             "    agents: [4, 12]\n"
                             "    seeds: [0, 3]\n";
    solvers_ = mapfw::test::stepwise_solver() + ",greedy";
  }

  std::pair<int, std::string> mapfw(std::vector<std::string> args, const std::string& log) {
    args.insert(args.begin(), mapfw::test::mapfw_binary());
    return mapfw::test::run_command(args, dir_ / log, 120000);
  }

  std::filesystem::path dir_;
  std::string suite_, solvers_;
};

TEST_F(EvalThroughService, WorkersAndReportFromTheDatabaseEqualTheInProcessRun) {
  const auto local = dir_ / "local.jsonl", served = dir_ / "served.jsonl", db = dir_ / "results.sqlite";
  auto [rc1, out1] = mapfw({"eval", "--suite", suite_, "--solver", solvers_, "--threads", "2", "--out", local.string()},
                           "local.log");
  ASSERT_EQ(rc1, 0) << out1;
  auto [rc2, out2] = mapfw({"eval", "--suite", suite_, "--solver", solvers_, "--workers", "2", "--shard-size", "5", "--db",
                            db.string(), "--out", served.string()},
                           "served.log");
  ASSERT_EQ(rc2, 0) << out2;
  EXPECT_NE(out2.find("embedded coordinator with 2 worker process(es)"), std::string::npos) << out2;
  EXPECT_NE(out2.find("service 52/52"), std::string::npos) << out2;  // progress reached the end
  EXPECT_NE(out2.find("jobs 1-2"), std::string::npos) << out2;

  // (3 maps x 2 agents x 3 seeds + 2 x 2 x 2) x 2 solvers = 52 episodes, in the same order.
  const auto expected = episodes_without_wall(local);
  ASSERT_EQ(expected.size(), 52u);
  EXPECT_EQ(episodes_without_wall(served), expected);
  EXPECT_EQ(table_lines(out2), table_lines(out1));
  EXPECT_EQ(table_lines(out1).size(), 2u * (2 + 4));  // per family: header, column names, 2 agents x 2 solvers

  // The report from the database equals the report from the in-process file.
  auto [rc3, out3] = mapfw({"report", "--results", local.string(), "--out", (dir_ / "report-local").string()}, "r1.log");
  ASSERT_EQ(rc3, 0) << out3;
  auto [rc4, out4] = mapfw({"report", "--db", db.string(), "--out", (dir_ / "report-db").string()}, "r2.log");
  ASSERT_EQ(rc4, 0) << out4;
  const std::vector<std::string> timing = {"wall_ms", "wall_ms_ci95"};
  EXPECT_EQ(without_columns(read_text(dir_ / "report-db" / "summary.csv"), timing),
            without_columns(read_text(dir_ / "report-local" / "summary.csv"), timing));
  EXPECT_EQ(without_columns(read_text(dir_ / "report-db" / "episodes.csv"), timing),
            without_columns(read_text(dir_ / "report-local" / "episodes.csv"), timing));
  EXPECT_NE(read_text(dir_ / "report-db" / "index.html").find("<svg"), std::string::npos);

  // One job of the file: the second family only.
  auto [rc5, out5] = mapfw({"report", "--db", db.string(), "--job", "2", "--out", (dir_ / "report-job2").string()}, "r3.log");
  ASSERT_EQ(rc5, 0) << out5;
  EXPECT_NE(out5.find("16 episode(s), 1 family"), std::string::npos) << out5;
  auto [rc6, out6] = mapfw({"report", "--db", db.string(), "--job", "9", "--out", (dir_ / "report-none").string()}, "r4.log");
  EXPECT_EQ(rc6, 2) << out6;
  EXPECT_NE(out6.find("no job 9"), std::string::npos) << out6;
  auto [rc7, out7] = mapfw({"report", "--db", (dir_ / "missing.sqlite").string(), "--out", (dir_ / "x").string()}, "r5.log");
  EXPECT_EQ(rc7, 2) << out7;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "missing.sqlite"));
  auto [rc8, out8] = mapfw({"report", "--out", (dir_ / "y").string()}, "r6.log");  // neither --results nor --db
  EXPECT_EQ(rc8, 2) << out8;
}

TEST_F(EvalThroughService, CoordinatorModeEqualsTheInProcessRun) {
  const std::string token_file = mapfw::test::write_token(dir_);
  Process serve({mapfw::test::mapfw_binary(), "serve", "--db", (dir_ / "c.sqlite").string(), "--port", "0",
                 "--metrics-port", "0", "--token-file", token_file},
                (dir_ / "serve.log").string());
  const auto port = serve.wait_for("listening on 127\\.0\\.0\\.1:([0-9]+)");
  ASSERT_TRUE(port) << serve.output();
  const std::string address = "127.0.0.1:" + *port;
  Process w1({mapfw::test::mapfw_binary(), "work", "--coordinator", address, "--token-file", token_file, "--name", "a"},
             (dir_ / "w1.log").string());
  Process w2({mapfw::test::mapfw_binary(), "work", "--coordinator", address, "--token-file", token_file, "--name", "b"},
             (dir_ / "w2.log").string());

  const std::vector<std::string> job = {"eval", "--family", "random", "--count", "4", "--seed", "11", "--agents", "8,24",
                                        "--seeds", "0-2", "--max-steps", "48", "--solver", solvers_};
  auto local_args = job, remote_args = job;
  local_args.insert(local_args.end(), {"--out", (dir_ / "local.jsonl").string()});
  remote_args.insert(remote_args.end(),
                     {"--coordinator", address, "--token-file", token_file, "--out", (dir_ / "remote.jsonl").string()});
  auto [rc1, out1] = mapfw(local_args, "local.log");
  ASSERT_EQ(rc1, 0) << out1;
  auto [rc2, out2] = mapfw(remote_args, "remote.log");
  ASSERT_EQ(rc2, 0) << out2 << serve.output();
  const auto expected = episodes_without_wall(dir_ / "local.jsonl");
  ASSERT_EQ(expected.size(), 48u);
  EXPECT_EQ(episodes_without_wall(dir_ / "remote.jsonl"), expected);
  EXPECT_EQ(table_lines(out2), table_lines(out1));

  // Without the token the coordinator refuses: exit 4.
  std::filesystem::create_directories(dir_ / "bad");
  auto bad = job;
  bad.insert(bad.end(), {"--coordinator", address, "--token-file", mapfw::test::write_token(dir_ / "bad", "wrong")});
  auto [rc3, out3] = mapfw(bad, "bad-token.log");
  EXPECT_EQ(rc3, 4) << out3;
}

// A MAPF-World solver: the weight file is uploaded once, fetched by the worker
// by its file SHA-256 (as `sha256sum` computes it), and every row names the model
// by one identity, the SHA-256 of its content: the in-process JSON lines, the
// service's JSON lines and the rows of its results database all carry it.
TEST_F(EvalThroughService, ModelSolverThroughWorkersEqualsTheInProcessRun) {
  const std::string model = (dir_ / "tiny.mfw").string();
  auto [rc0, out0] = mapfw({"model", "init", "--config", "tiny", "--seed", "3", "-o", model}, "model.log");
  ASSERT_EQ(rc0, 0) << out0;
  const auto sum = mapfw::test::run_shell("sha256sum " + model);  // independent of our code
  ASSERT_EQ(sum.code, 0) << sum.out;
  const std::string sha256 = sum.out.substr(0, sum.out.find(' '));
  ASSERT_EQ(sha256.size(), 64u) << sum.out;
  EXPECT_NE(out0.find(sha256), std::string::npos) << "model init names the file by its SHA-256\n" << out0;
  const std::string name = mapfw::model::content_sha256(mapfw::model::read_weights(model));
  ASSERT_NE(name, sha256);
  EXPECT_NE(out0.find("model " + name), std::string::npos) << out0;

  const std::vector<std::string> job = {"eval", "--family", "random", "--count", "2", "--agents", "4", "--seeds", "0-1",
                                        "--max-steps", "12", "--solver", "mapfw-fast,slow:2", "--model", model};
  const auto db = dir_ / "served.sqlite";
  auto local_args = job, served_args = job;
  local_args.insert(local_args.end(), {"--out", (dir_ / "local.jsonl").string()});
  served_args.insert(served_args.end(), {"--workers", "1", "--db", db.string(), "--out", (dir_ / "served.jsonl").string()});
  auto [rc1, out1] = mapfw(local_args, "local.log");
  ASSERT_EQ(rc1, 0) << out1;
  auto [rc2, out2] = mapfw(served_args, "served.log");
  ASSERT_EQ(rc2, 0) << out2;
  const auto expected = episodes_without_wall(dir_ / "local.jsonl");
  ASSERT_EQ(expected.size(), 8u);  // slow:2, the short spelling, needs the model too
  for (const auto& row : expected) EXPECT_EQ(row["model_hash"], name) << row.dump();
  EXPECT_EQ(episodes_without_wall(dir_ / "served.jsonl"), expected);

  // The results database as the coordinator wrote it (what `mapfw results` and SQL read).
  mapfw::storage::Database sql(db.string());
  auto st = sql.prepare("SELECT model_hash, COUNT(*) FROM episodes GROUP BY model_hash");
  ASSERT_TRUE(st.step());
  EXPECT_EQ(st.text(0), name);
  EXPECT_EQ(st.int64(1), 8);
  EXPECT_FALSE(st.step()) << "one model, one name";
}

// Pids of the `mapfw work` processes an embedded `mapfw eval` (pid `parent`)
// started: their token file is named after it. Zombies count as gone.
std::vector<pid_t> embedded_workers_of(pid_t parent) {
  std::vector<pid_t> out;
  const std::string tag = "mapfw-embedded-" + std::to_string(parent) + "-";
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmdline = read_text(entry.path() / "cmdline"), stat = read_text(entry.path() / "stat");
    const size_t paren = stat.rfind(')');
    if (paren == std::string::npos || paren + 2 >= stat.size() || stat[paren + 2] == 'Z') continue;
    std::replace(cmdline.begin(), cmdline.end(), '\0', ' ');
    if (cmdline.find(" work ") != std::string::npos && cmdline.find(tag) != std::string::npos)
      out.push_back(static_cast<pid_t>(std::stoi(name)));
  }
  return out;
}

TEST_F(EvalThroughService, WorkersStopWhenTheEmbeddedCoordinatorIsKilled) {
  // A job long enough to be killed in the middle (about 12,000 PIBT episodes).
  Process eval({mapfw::test::mapfw_binary(), "eval", "--family", "random", "--count", "8", "--agents", "8,16,32",
                "--seeds", "0-499", "--solver", "pibt", "--workers", "2"},
               (dir_ / "killed-eval.log").string());
  const pid_t parent = eval.pid();
  std::vector<pid_t> workers;
  mapfw::test::eventually(
      [&] {
        workers = embedded_workers_of(parent);
        return workers.size() >= 2;
      },
      mapfw::test::kHangGuard, std::chrono::milliseconds(50));
  ASSERT_EQ(workers.size(), 2u) << eval.output();
  // Killed once the workers are at work (a worker that cannot register exits anyway).
  ASSERT_TRUE(eval.wait_for("service [1-9][0-9]*/12000", 60000)) << eval.output();
  eval.kill_now();  // SIGKILL: no destructor stops the workers
  const bool gone = mapfw::test::eventually([&] { return embedded_workers_of(parent).empty(); }, mapfw::test::kHangGuard,
                                            std::chrono::milliseconds(50));
  EXPECT_TRUE(gone) << "the workers outlived their coordinator";
  for (pid_t p : embedded_workers_of(parent)) kill(p, SIGKILL);  // never leave them behind
}

TEST_F(EvalThroughService, RefusedJobExitsSixNamingTheField) {
  // 500 agents do not fit 17-21 cell random maps: the coordinator refuses the spec.
  auto [rc, out] = mapfw({"eval", "--family", "random", "--count", "2", "--agents", "8,500", "--solver", "greedy", "--workers",
                          "1"},
                         "refused.log");
  EXPECT_EQ(rc, 6) << out;
  EXPECT_NE(out.find("agents"), std::string::npos) << out;
}

}  // namespace
