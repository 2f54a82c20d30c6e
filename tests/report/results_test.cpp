#include <gtest/gtest.h>

#include <sstream>

#include "mapfw/core/errors.hpp"
#include "mapfw/eval/suite.hpp"
#include "mapfw/report/html_report.hpp"
#include "mapfw/report/results.hpp"
#include "test_files.hpp"

namespace mapfw::report {
namespace {

eval::SuiteRecord record(const std::string& family, const std::string& solver, int agents, double csr, long soc) {
  eval::SuiteRecord r;
  r.suite = "s";
  r.family = family;
  r.episode.solver = solver;
  r.episode.map_name = "m \"1\"";
  r.episode.map_hash = 0xabcdef;
  r.episode.agents = agents;
  r.episode.seed = 3;
  r.episode.max_steps = 128;
  r.episode.metrics.csr = csr;
  r.episode.metrics.isr = csr;
  r.episode.metrics.soc = soc;
  r.episode.metrics.makespan = 20;
  r.episode.metrics.steps = 20;
  r.episode.metrics.wall_ms = 1.5;
  return r;
}

TEST(Results, JsonLinesRoundTripThroughSuiteRecords) {
  std::stringstream in;
  in << eval::suite_record_json(record("random", "pibt", 8, 1.0, 100)) << "\n\n"
     << eval::suite_record_json(record("mazes", "greedy", 16, 0.0, 2048)) << "\n";
  const auto rows = eval::parse_results_jsonl(in, "r.jsonl");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].suite, "s");
  EXPECT_EQ(rows[0].family, "random");
  EXPECT_EQ(rows[0].episode.solver, "pibt");
  EXPECT_EQ(rows[0].episode.map_name, "m \"1\"");
  EXPECT_EQ(rows[0].episode.map_hash, 0xabcdefu);
  EXPECT_EQ(rows[0].episode.seed, 3u);
  EXPECT_EQ(rows[1].episode.metrics.soc, 2048);
  EXPECT_EQ(rows[1].episode.agents, 16);
  EXPECT_DOUBLE_EQ(rows[1].episode.metrics.wall_ms, 1.5);
}

TEST(Results, BadLinesNameTheLineAndField) {
  std::stringstream broken;
  broken << eval::suite_record_json(record("random", "pibt", 8, 1.0, 100)) << "\n{\"solver\":\n";
  try {
    eval::parse_results_jsonl(broken, "r.jsonl");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
  }
  std::stringstream missing("{\"solver\":\"x\",\"map\":\"m\",\"agents\":2,\"seed\":0,\"max_steps\":9,\"isr\":1,"
                            "\"soc\":1,\"makespan\":1,\"steps\":1,\"wall_ms\":1}\n");
  try {
    eval::parse_results_jsonl(missing, "r.jsonl");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'csr'"), std::string::npos) << e.what();
  }
  std::stringstream wrong("{\"solver\":\"x\",\"map\":\"m\",\"agents\":\"two\"}\n");
  EXPECT_THROW(eval::parse_results_jsonl(wrong, "r.jsonl"), InputError);
  EXPECT_THROW(eval::read_results_jsonl("/no/such/results.jsonl"), InputError);
}

TEST(Results, SummaryGroupsByFamilyInOrderThenSolverAndAgents) {
  std::vector<eval::SuiteRecord> rows;
  auto add = [&](const eval::SuiteRecord& r) { rows.push_back({r.suite, r.family, r.episode}); };
  add(record("mazes", "pibt", 16, 1.0, 100));
  add(record("mazes", "pibt", 16, 0.0, 300));
  add(record("mazes", "greedy", 8, 1.0, 50));
  add(record("random", "pibt", 8, 1.0, 10));
  const auto fams = summarize_results(rows);
  ASSERT_EQ(fams.size(), 2u);
  EXPECT_EQ(fams[0].family, "mazes");  // first seen, not alphabetical
  EXPECT_EQ(fams[0].solvers, (std::vector<std::string>{"greedy", "pibt"}));
  EXPECT_EQ(fams[0].agents, (std::vector<int>{8, 16}));
  ASSERT_EQ(fams[0].rows.size(), 2u);
  const auto& pibt16 = fams[0].rows[1];
  EXPECT_EQ(pibt16.solver, "pibt");
  EXPECT_EQ(pibt16.episodes, 2);
  EXPECT_DOUBLE_EQ(pibt16.csr.mean, 0.5);
  EXPECT_DOUBLE_EQ(pibt16.soc.mean, 200.0);
  const std::string csv = summary_csv(fams);
  EXPECT_NE(csv.find("mazes,pibt,16,2,0,0.5000,"), std::string::npos) << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);  // header + 3 rows
  const std::string episodes = episodes_csv(rows);
  EXPECT_EQ(std::count(episodes.begin(), episodes.end(), '\n'), 5);
}

TEST(Results, InstanceSchemesAreNeverAveragedTogether) {
  // A line written before the field existed (no instance_scheme) and a new one,
  // same family, solver and agents: two rows, the old one labelled.
  const eval::SuiteRecord now = record("random", "pibt", 8, 1.0, 100);
  std::string old_line = eval::suite_record_json(record("random", "pibt", 8, 0.0, 1024));
  const std::string field = "\"instance_scheme\":\"pogema-numpy\",";
  ASSERT_NE(old_line.find(field), std::string::npos) << old_line;
  old_line.erase(old_line.find(field), field.size());
  std::stringstream in(eval::suite_record_json(now) + "\n" + old_line + "\n");
  const auto rows = eval::parse_results_jsonl(in, "r.jsonl");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].episode.instance_scheme, "pogema-numpy");
  EXPECT_EQ(rows[1].episode.instance_scheme, "mapfw-xoshiro");
  const auto fams = summarize_results(rows);
  ASSERT_EQ(fams.size(), 1u);
  ASSERT_EQ(fams[0].rows.size(), 2u);
  EXPECT_EQ(fams[0].solvers, (std::vector<std::string>{"pibt", "pibt [mapfw-xoshiro]"}));
  for (const auto& r : fams[0].rows) EXPECT_EQ(r.episodes, 1);
  const std::string csv = summary_csv(fams);
  EXPECT_NE(csv.find(",pogema-numpy,"), std::string::npos) << csv;  // then CSR's Wilson interval, last
  EXPECT_NE(csv.find(",mapfw-xoshiro,"), std::string::npos) << csv;
  // episodes.csv: the scheme column, then the (here empty) model_hash column last.
  EXPECT_NE(episodes_csv(rows).find(",mapfw-xoshiro,\n"), std::string::npos) << episodes_csv(rows);
}

TEST(Results, TwoModelsWithTheSameSolverNamesAreTwoCells) {
  // Two weight files, both evaluated as mapfw-fast and mapfw-slow2 on the same 16 episodes:
  // a cell per (solver, model), never one cell of 32 episodes with mixed means.
  const std::string model_a = "3f" + std::string(62, 'a'), model_b = "3f" + std::string(62, 'b');
  std::vector<eval::SuiteRecord> rows;
  for (const std::string& model : {model_a, model_b})
    for (const char* solver : {"mapfw-fast", "mapfw-slow2"})
      for (int seed = 0; seed < 16; ++seed) {
        auto r = record("random", solver, 8, model == model_a ? 1.0 : 0.0, model == model_a ? 100 : 300);
        r.episode.seed = static_cast<uint64_t>(seed);
        r.episode.model_hash = model;
        rows.push_back(r);
      }
  rows.push_back(record("random", "pibt", 8, 1.0, 120));  // no model: its plain name
  const auto fams = summarize_results(rows);
  ASSERT_EQ(fams.size(), 1u);
  // The models share "3f": the shortest prefix that tells them apart is 3 digits, so the
  // labels take the minimum of 8.
  ASSERT_EQ(fams[0].rows.size(), 5u);
  EXPECT_EQ(fams[0].solvers, (std::vector<std::string>{"mapfw-fast @3faaaaaa", "mapfw-fast @3fbbbbbb",
                                                       "mapfw-slow2 @3faaaaaa", "mapfw-slow2 @3fbbbbbb", "pibt"}));
  for (const auto& row : fams[0].rows) {
    if (row.solver == "pibt") continue;
    EXPECT_EQ(row.episodes, 16) << row.solver;
    const bool is_a = row.solver.find("@3faaaaaa") != std::string::npos;
    EXPECT_DOUBLE_EQ(row.csr.mean, is_a ? 1.0 : 0.0) << row.solver;
    EXPECT_DOUBLE_EQ(row.soc.mean, is_a ? 100.0 : 300.0) << row.solver;
  }
  EXPECT_EQ(fams[0].models.size(), 4u);
  EXPECT_EQ(fams[0].models.at("mapfw-fast @3faaaaaa"), model_a);
  EXPECT_EQ(fams[0].models.at("mapfw-slow2 @3fbbbbbb"), model_b);
  EXPECT_EQ(fams[0].models.count("pibt"), 0u);
  const std::string csv = summary_csv(fams);
  EXPECT_NE(csv.find("random,mapfw-fast @3faaaaaa,8,16,0,1.0000,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("random,mapfw-fast @3fbbbbbb,8,16,0,0.0000,"), std::string::npos) << csv;
  // The page says which model each column is, in full.
  const std::string html = render_report_html(fams, {});
  EXPECT_NE(html.find("<tr data-model-of=\"mapfw-fast @3fbbbbbb\"><td>mapfw-fast @3fbbbbbb</td><td class=\"model\">" + model_b),
            std::string::npos);
  EXPECT_NE(html.find("<g class=\"series\" data-solver=\"mapfw-slow2 @3faaaaaa\""), std::string::npos);
  // episodes.csv tells the two models apart too: model_hash is its last column, after
  // instance_scheme, the full SHA-256 on a model's rows and empty on a row without a model.
  const std::string episodes = episodes_csv(rows);
  std::istringstream lines(episodes);
  std::string line;
  ASSERT_TRUE(std::getline(lines, line));
  EXPECT_EQ(line.substr(line.rfind(",instance_scheme,") + 1), "instance_scheme,model_hash") << line;
  const std::string scheme = kInstanceScheme;
  int with_a = 0, with_b = 0, without = 0;
  while (std::getline(lines, line)) {
    const bool is_pibt = line.rfind("s,random,pibt,", 0) == 0;
    if (line.ends_with("," + scheme + "," + model_a)) ++with_a;
    else if (line.ends_with("," + scheme + "," + model_b)) ++with_b;
    else if (is_pibt && line.ends_with("," + scheme + ",")) ++without;
    else ADD_FAILURE() << "a row without its model in the last column: " << line;
    EXPECT_EQ(is_pibt, line.find(model_a) == std::string::npos && line.find(model_b) == std::string::npos) << line;
  }
  EXPECT_EQ(with_a, 32);  // mapfw-fast and mapfw-slow2, 16 episodes each
  EXPECT_EQ(with_b, 32);
  EXPECT_EQ(without, 1);
}

TEST(Results, OneModelPerSolverKeepsThePlainNames) {
  std::vector<eval::SuiteRecord> rows;
  for (int seed = 0; seed < 3; ++seed) {
    auto r = record("mazes", "mapfw-fast", 8, 1.0, 100);
    r.episode.model_hash = std::string(64, 'c');
    rows.push_back(r);
  }
  const auto fams = summarize_results(rows);
  ASSERT_EQ(fams[0].rows.size(), 1u);
  EXPECT_EQ(fams[0].rows[0].solver, "mapfw-fast");
  EXPECT_EQ(fams[0].rows[0].episodes, 3);
  EXPECT_EQ(fams[0].models.at("mapfw-fast"), std::string(64, 'c'));
  // Labels are decided over every family: "mazes" has one model, but another family's
  // second model makes the same label name the same model everywhere.
  auto other = record("random", "mapfw-fast", 8, 0.0, 200);
  other.episode.model_hash = std::string(64, 'd');
  rows.push_back(other);
  const auto labels = solver_labels(rows);
  EXPECT_EQ(labels.front(), "mapfw-fast @cccccccc");
  EXPECT_EQ(labels.back(), "mapfw-fast @dddddddd");
}

TEST(Report, WritesHtmlWithFivePlotsPerFamilyAndTheCsvFiles) {
  std::vector<eval::SuiteRecord> rows;
  for (int n : {4, 8})
    for (const char* fam : {"random", "warehouse"})
      for (const char* solver : {"greedy", "pibt"}) {
        const auto r = record(fam, solver, n, n == 4 ? 1.0 : 0.5, 10 * n);
        rows.push_back({r.suite, r.family, r.episode});
      }
  test::TempDir dir;
  const ReportFiles files = write_report(rows, dir.file("out"), {"T <1>", "r.jsonl"});
  std::ifstream in(files.html);
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto count = [&](const std::string& needle) {
    size_t n = 0;
    for (size_t p = html.find(needle); p != std::string::npos; p = html.find(needle, p + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\""), 10u);
  EXPECT_EQ(count("data-metric=\"csr\""), 2u);
  EXPECT_EQ(count("data-metric=\"isr\""), 2u);
  EXPECT_EQ(count("data-metric=\"wall_ms\""), 2u);
  EXPECT_EQ(count("<polyline class=\"line\""), 20u);  // 2 families x 5 metrics (CSR, ISR, SoC, makespan, runtime) x 2 solvers
  EXPECT_EQ(count("<title>T &lt;1&gt;</title>"), 1u);
  EXPECT_EQ(count("<tr data-solver="), 8u);
  EXPECT_EQ(html.find("http://") , html.find("http://www.w3.org/2000/svg"));  // no other URL: nothing fetched
  EXPECT_TRUE(std::filesystem::exists(files.summary_csv));
  EXPECT_TRUE(std::filesystem::exists(files.episodes_csv));
}

}  // namespace
}  // namespace mapfw::report
