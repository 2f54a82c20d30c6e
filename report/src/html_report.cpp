#include "mapfw/report/html_report.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "mapfw/core/atomic_file.hpp"
#include "mapfw/report/svg_plot.hpp"

namespace mapfw::report {

namespace {

// How a metric's band is drawn: a rate of episodes (CSR: 0 or 1 each) gets its Wilson score
// interval; a mean of fractions (ISR) mean ± 1.96 standard errors cut to [0, 1]; the rest mean ±.
enum class Band { Wilson, UnitClipped, Normal };
struct Metric {
  const char* key;
  const char* label;
  bool unit_interval;
  Band band;
  Summary eval::TableRow::*field;
};
const Metric kMetrics[] = {
    {"csr", "success rate (CSR)", true, Band::Wilson, &eval::TableRow::csr},
    {"isr", "agents on goal (ISR)", true, Band::UnitClipped, &eval::TableRow::isr},
    {"soc", "sum of costs (SoC)", false, Band::Normal, &eval::TableRow::soc},
    {"makespan", "makespan", false, Band::Normal, &eval::TableRow::makespan},
    {"wall_ms", "runtime (ms per episode)", false, Band::Normal, &eval::TableRow::wall_ms},
};

PlotPoint point_of(double x, const Summary& v, Band band) {
  PlotPoint p{x, v.mean, v.ci95};
  if (band == Band::Wilson) {
    const Interval w = wilson_interval(v.mean, v.n);
    p.has_bounds = true, p.lo = w.lo, p.hi = w.hi;
  } else if (band == Band::UnitClipped) {
    p.has_bounds = true, p.lo = std::max(0.0, v.mean - v.ci95), p.hi = std::min(1.0, v.mean + v.ci95);
  }
  return p;
}

std::string plot_for(const FamilySummary& f, const Metric& m) {
  PlotSpec spec;
  spec.title = f.family.empty() ? m.label : f.family + ": " + m.label;
  spec.x_label = "agents";
  spec.y_label = m.label;
  spec.unit_interval = m.unit_interval;
  spec.data = {{"family", f.family}, {"metric", m.key}};
  for (int a : f.agents) spec.x_ticks.push_back(a);
  spec.log_x = geometric(spec.x_ticks);
  if (spec.log_x) spec.x_label = "agents (log scale)";
  for (size_t i = 0; i < f.solvers.size(); ++i) {
    PlotSeries s;
    s.label = f.solvers[i];
    s.color = series_color(i);
    for (const auto& row : f.rows)
      if (row.solver == f.solvers[i] && row.episodes > 0) {
        const Summary& v = row.*(m.field);
        s.points.push_back(point_of(static_cast<double>(row.agents), v, m.band));
      }
    spec.series.push_back(std::move(s));
  }
  return render_line_plot(spec);
}

std::string cell(const char* cls, const Summary& v) {
  return "<td class=\"" + std::string(cls) + "\">" + format_number(v.mean) + "<span class=\"ci\"> ± " + format_number(v.ci95) +
         "</span></td>";
}

// CSR with its Wilson interval, which stays inside [0, 1].
std::string rate_cell(const Summary& v) {
  const Interval w = wilson_interval(v.mean, v.n);
  return "<td class=\"csr\">" + format_number(v.mean) + "<span class=\"ci\"> [" + format_number(w.lo) + ", " +
         format_number(w.hi) + "]</span></td>";
}

std::string table_for(const FamilySummary& f) {
  std::string t = "<table class=\"summary\" data-family=\"" + xml_escape(f.family) +
                  "\">\n<thead><tr><th>solver</th><th>agents</th><th>episodes</th><th>CSR</th><th>ISR</th><th>SoC</th>"
                  "<th>makespan</th><th>ms / episode</th></tr></thead>\n<tbody>\n";
  for (const auto& r : f.rows) {
    t += "<tr data-solver=\"" + xml_escape(r.solver) + "\" data-agents=\"" + std::to_string(r.agents) + "\"><td>" +
         xml_escape(r.solver) + "</td><td class=\"agents\">" + std::to_string(r.agents) + "</td><td class=\"episodes\">" +
         std::to_string(r.episodes) + (r.skipped ? " (+" + std::to_string(r.skipped) + " skipped)" : "") + "</td>" +
         rate_cell(r.csr) + cell("isr", r.isr) + cell("soc", r.soc) + cell("makespan", r.makespan) + cell("wall_ms", r.wall_ms) +
         "</tr>\n";
  }
  return t + "</tbody></table>\n";
}

// Which model each solver label of the family ran on (nothing when none ran one).
std::string models_for(const FamilySummary& f) {
  if (f.models.empty()) return "";
  std::string t = "<table class=\"models\" data-family=\"" + xml_escape(f.family) +
                  "\">\n<thead><tr><th>solver</th><th>model (SHA-256 of its content)</th></tr></thead>\n<tbody>\n";
  for (const auto& [label, hash] : f.models)
    t += "<tr data-model-of=\"" + xml_escape(label) + "\"><td>" + xml_escape(label) + "</td><td class=\"model\">" +
         xml_escape(hash) + "</td></tr>\n";
  return t + "</tbody></table>\n";
}

const char* kStyle = R"(body{font-family:sans-serif;margin:24px;color:#222;max-width:1200px}
h1{font-size:22px}h2{font-size:18px;margin-top:32px;border-bottom:1px solid #ccc}
.plots{display:flex;flex-wrap:wrap;gap:12px}
table{border-collapse:collapse;margin-top:12px;font-size:13px}
th,td{border:1px solid #ccc;padding:3px 8px;text-align:right}th{background:#f3f3f3}
td:first-child{text-align:left}table.run td{text-align:left}.ci{color:#777;font-size:11px}.meta{color:#555;font-size:13px})";

void write_file(const std::filesystem::path& path, const std::string& text) { write_file_atomically(path, text); }

}  // namespace

std::string render_report_html(const std::vector<FamilySummary>& families, const ReportOptions& options) {
  size_t episodes = 0;
  for (const auto& f : families)
    for (const auto& r : f.rows) episodes += static_cast<size_t>(r.episodes);
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + xml_escape(options.title) +
                     "</title>\n<style>" + kStyle + "</style></head>\n<body>\n<h1>" + xml_escape(options.title) + "</h1>\n";
  html += "<p class=\"meta\">" + std::to_string(episodes) + " episodes in " + std::to_string(families.size()) + " famil" +
          (families.size() == 1 ? "y" : "ies") + (options.source.empty() ? "" : " from " + xml_escape(options.source)) +
          ". CSR intervals are 95% Wilson score intervals over the episodes; the other bands and ± are 95% confidence "
          "intervals (1.96 standard errors), ISR's cut to [0, 1]. Markers differ by solver and lines are drawn a few "
          "pixels apart, so equal lines stay visible. SoC and makespan count the full horizon for agents that did "
          "not stay on their goal.</p>\n";
  if (!options.metadata.empty()) {
    html += "<table class=\"run\">\n<tbody>\n";
    for (const auto& [key, value] : options.metadata)
      html += "<tr data-key=\"" + xml_escape(key) + "\"><th>" + xml_escape(key) + "</th><td>" + xml_escape(value) + "</td></tr>\n";
    html += "</tbody></table>\n";
  }
  for (const auto& f : families) {
    html += "<section class=\"family\" data-family=\"" + xml_escape(f.family) + "\">\n<h2>" +
            xml_escape(f.family.empty() ? "(no family)" : f.family) + "</h2>\n<div class=\"plots\">\n";
    for (const auto& m : kMetrics) html += plot_for(f, m);
    html += "</div>\n" + table_for(f) + models_for(f) + "</section>\n";
  }
  return html + "</body></html>\n";
}

ReportFiles write_report(const std::vector<eval::SuiteRecord>& rows, const std::string& dir, const ReportOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw std::runtime_error(dir + ": cannot create the report folder");
  const auto families = summarize_results(rows);
  ReportFiles files{(fs::path(dir) / "index.html").string(), (fs::path(dir) / "summary.csv").string(),
                    (fs::path(dir) / "episodes.csv").string()};
  write_file(files.html, render_report_html(families, options));
  write_file(files.summary_csv, summary_csv(families));
  write_file(files.episodes_csv, episodes_csv(rows));
  return files;
}

}  // namespace mapfw::report
