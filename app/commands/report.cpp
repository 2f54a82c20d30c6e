// mapfw report: episode results -> a self-contained HTML report with SVG plots
// (success rate, SoC, makespan against agents, per family, one line per solver
// with 95% bands), a table, and the same numbers as CSV. The episodes come from
// `mapfw eval --out` JSON-lines files or from a coordinator's results database
// (`mapfw serve --db`, `mapfw eval --workers N --db`).
#include <iostream>
#include <optional>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "mapfw/embedded/stored_results.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/report/html_report.hpp"

namespace {

struct Options {
  std::vector<std::string> results;
  std::string db, out, title = "mapfw results";
  int64_t job = 0;
};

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
      const std::optional<int64_t> job = o.job > 0 ? std::optional<int64_t>(o.job) : std::nullopt;
      rows = mapfw::embedded::read_stored_results(o.db, job);
      source = o.db + (job ? " (job " + std::to_string(*job) + ")" : "");
    }
  } catch (const mapfw::InputError& e) {
    throw mapfw::app::CommandFailed(e.what(), 2);
  }
  if (rows.empty()) throw mapfw::app::CommandFailed("no episode rows in " + source, 2);
  rp::ReportOptions options;
  options.title = o.title;
  options.source = source;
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
  std::cout << "\nwrote " << files.html << ", " << files.summary_csv << ", " << files.episodes_csv << "\n";
}

const bool registered = mapfw::app::register_command({"report", [](CLI::App& root) {
  auto opts = std::make_shared<Options>();
  auto* cmd = root.add_subcommand("report", "Turn episode results into an HTML report with plots and CSV tables");
  auto* results = cmd->add_option("--results", opts->results, "JSON-lines file(s) written by `mapfw eval --out` (repeatable)");
  auto* db = cmd->add_option("--db", opts->db, "a coordinator's results database (mapfw serve --db, mapfw eval --workers N --db)")
                 ->excludes(results);
  cmd->add_option("--job", opts->job, "with --db: only this job (default: every eval job in the file)")
      ->needs(db)
      ->check(CLI::PositiveNumber);
  cmd->add_option("--out", opts->out, "output folder (index.html, summary.csv, episodes.csv)")->required();
  cmd->add_option("--title", opts->title, "page title");
  cmd->callback([opts] {
    if (opts->results.empty() && opts->db.empty())
      throw mapfw::app::CommandFailed("give the episodes: --results FILE.jsonl or --db FILE.sqlite", 2);
    run(*opts);
  });
}, 35});

}  // namespace
