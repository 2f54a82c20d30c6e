// mapfw report: episode results -> a self-contained HTML report with SVG plots
// (success rate, SoC, makespan against agents, per family, one line per solver
// with 95% bands), a table, and the same numbers as CSV. The episodes come from
// `mapfw eval --out` JSON-lines files or from a coordinator's results database
// (`mapfw serve --db`, `mapfw eval --workers N --db`). `--compare A B` adds the paired
// comparison of two solvers (or one solver on two models) on the episodes both ran.
#include <unistd.h>

#include <ctime>
#include <filesystem>
#include <set>
#include <thread>
#include <fstream>
#include <iostream>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "mapfw/embedded/stored_results.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/report/html_report.hpp"
#include "mapfw/report/paired.hpp"

namespace {

struct Options {
  std::vector<std::string> results;
  std::vector<std::string> compare;  // pairs of labels: A B [A B ...]
  std::string db, out, title = "mapfw results";
  std::vector<int64_t> jobs;
};

// What the page says about the run: this mapfw, when and where the report was made, and what the
// rows (and, from a database, their jobs) say about the runs behind them.
std::vector<std::pair<std::string, std::string>> run_metadata(const Options& o,
                                                               const std::vector<mapfw::eval::SuiteRecord>& rows) {
  std::set<std::string> suites, horizons, models, schemes, solvers;
  for (const auto& r : rows) {
    suites.insert(r.suite.empty() ? "(none)" : r.suite);
    horizons.insert(std::to_string(r.episode.max_steps));
    if (!r.episode.model_hash.empty()) models.insert(r.episode.model_hash);
    schemes.insert(r.episode.instance_scheme);
    solvers.insert(r.episode.solver);
  }
  auto joined = [](const std::set<std::string>& values) {
    std::string out;
    for (const auto& v : values) out += (out.empty() ? "" : ", ") + v;
    return out;
  };
  char host[256] = "";
  gethostname(host, sizeof host - 1);
  const std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  std::vector<std::pair<std::string, std::string>> m = {
      {"report by", mapfw::app::kMapfwVersion},
      {"made", date},
      {"machine", std::string(host) + ", " + std::to_string(std::thread::hardware_concurrency()) + " hardware threads"},
      {"suites", joined(suites)},
      {"solvers", joined(solvers)},
      {"horizons", joined(horizons)},
      {"models (SHA-256)", models.empty() ? "none" : joined(models)},
      {"instance schemes", joined(schemes)},
  };
  if (!o.db.empty())
    for (const auto& line : mapfw::embedded::stored_job_lines(o.db, o.jobs)) m.emplace_back("job", line);
  return m;
}

void run(const Options& o) {
  namespace rp = mapfw::report;
  std::vector<mapfw::eval::SuiteRecord> rows;
  std::string source;
  try {
    for (const auto& path : o.results) {
      auto part = mapfw::eval::read_results_jsonl(path);
      rows.insert(rows.end(), part.begin(), part.end());
      source += (source.empty() ? "" : ", ") + path;
    }
    if (!o.db.empty()) {
      rows = mapfw::embedded::read_stored_results(o.db, o.jobs);
      std::string ids;
      for (int64_t id : o.jobs) ids += (ids.empty() ? "" : ", ") + std::to_string(id);
      source = o.db + (o.jobs.empty() ? "" : (o.jobs.size() == 1 ? " (job " : " (jobs ") + ids + ")");
    }
  } catch (const mapfw::InputError& e) {
    throw mapfw::app::CommandFailed(e.what(), mapfw::ExitCode::Usage);
  }
  if (rows.empty()) throw mapfw::app::CommandFailed("no episode rows in " + source, mapfw::ExitCode::Usage);
  // The comparisons first: a label that names nothing fails before any file is written.
  std::vector<std::pair<std::string, std::vector<rp::PairedCell>>> comparisons;
  std::string paired_csv = rp::paired_csv_header();
  for (size_t i = 0; i + 1 < o.compare.size(); i += 2) {
    const std::string &a = o.compare[i], &b = o.compare[i + 1];
    try {
      auto cells = rp::compare_paired(rows, a, b);
      paired_csv += rp::paired_csv(cells, a, b);
      comparisons.emplace_back(rp::paired_table(cells, a, b), std::move(cells));
    } catch (const std::invalid_argument& e) {
      throw mapfw::app::CommandFailed(std::string("--compare: ") + e.what(), mapfw::ExitCode::Usage);
    }
  }
  rp::ReportOptions options;
  options.title = o.title;
  options.source = source;
  options.metadata = run_metadata(o, rows);
  rp::ReportFiles files;
  try {
    files = rp::write_report(rows, o.out, options);
  } catch (const std::runtime_error& e) {
    throw mapfw::app::CommandFailed(e.what());
  }
  const auto families = rp::summarize_results(rows);
  std::cout << rows.size() << " episode(s), " << families.size() << " famil" << (families.size() == 1 ? "y" : "ies") << "\n";
  for (const auto& f : families) {
    std::cout << "\n" << (f.family.empty() ? "(no family)" : f.family) << "\n" << mapfw::eval::format_table(f.rows);
  }
  std::string paired_path;
  if (!comparisons.empty()) {
    paired_path = (std::filesystem::path(o.out) / "paired.csv").string();
    std::ofstream out(paired_path, std::ios::binary);
    out << paired_csv;
    if (!out.flush()) throw mapfw::app::CommandFailed("cannot write " + paired_path);
  }
  for (const auto& [table, cells] : comparisons) std::cout << "\npaired: " << table;
  std::cout << "\nwrote " << files.html << ", " << files.summary_csv << ", " << files.episodes_csv
            << (paired_path.empty() ? "" : ", " + paired_path) << "\n";
}

const bool registered = mapfw::app::register_command({"report", [](CLI::App& root) {
  auto opts = std::make_shared<Options>();
  auto* cmd = root.add_subcommand("report", "Turn episode results into an HTML report with plots and CSV tables");
  auto* results = cmd->add_option("--results", opts->results, "JSON-lines file(s) written by `mapfw eval --out` (repeatable)");
  auto* db = cmd->add_option("--db", opts->db, "a coordinator's results database (mapfw serve --db, mapfw eval --workers N --db)")
                 ->excludes(results);
  cmd->add_option("--job", opts->jobs,
                  "with --db: only these jobs, a comma list (default: every eval job in the file; jobs whose families "
                  "share a name are reported apart, as 'FAMILY (job N)')")
      ->needs(db)
      ->delimiter(',')
      ->check(mapfw::app::positive_number());
  cmd->add_option("--out", opts->out, "output folder (index.html, summary.csv, episodes.csv)")->required();
  cmd->add_option("--title", opts->title, "page title");
  cmd->add_option("--compare", opts->compare,
                  "A B: the paired difference A - B (ISR, CSR) on the episodes both ran, per family and agents, "
                  "with 95% intervals; labels as in the table (\"NAME @HASH\" for one solver on several models); "
                  "repeatable; also written to paired.csv")
      ->expected(2)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->callback([opts] {
    if (opts->compare.size() % 2 != 0)
      throw mapfw::app::CommandFailed("--compare takes two labels, A and B (got " + std::to_string(opts->compare.size()) +
                                          " in all)", mapfw::ExitCode::Usage);
    if (opts->results.empty() && opts->db.empty())
      throw mapfw::app::CommandFailed("give the episodes: --results FILE.jsonl or --db FILE.sqlite", mapfw::ExitCode::Usage);
    run(*opts);
  });
}, 35});

}  // namespace
