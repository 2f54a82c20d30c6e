#include "mapfw/report/results.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "mapfw/core/csv_field.hpp"
#include "mapfw/eval/text_table.hpp"

namespace mapfw::report {

namespace {

constexpr size_t kMinModelPrefix = 8;

// The shortest prefix, of at least kMinModelPrefix characters, that tells every pair of `hashes` apart.
size_t distinguishing_prefix(const std::set<std::string>& hashes) {
  size_t len = kMinModelPrefix;
  std::string previous;
  for (const auto& h : hashes) {  // sorted: the longest common prefix is between neighbours
    size_t common = 0;
    while (common < h.size() && common < previous.size() && h[common] == previous[common]) ++common;
    len = std::max(len, common + 1);
    previous = h;
  }
  return len;
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

std::string pm(const Summary& s, int digits) { return fixed(s.mean, digits) + " ± " + fixed(s.ci95, digits); }

}  // namespace

std::vector<std::string> solver_labels(const std::vector<eval::SuiteRecord>& rows) {
  // The models each solver name ran on, over every family: a label means the same model everywhere.
  std::map<std::string, std::set<std::string>> models;
  for (const auto& r : rows) models[r.episode.solver].insert(r.episode.model_hash);
  std::map<std::string, size_t> prefix;
  for (const auto& [solver, hashes] : models)
    if (hashes.size() > 1) prefix[solver] = distinguishing_prefix(hashes);
  std::vector<std::string> labels;
  labels.reserve(rows.size());
  for (const auto& r : rows) {
    const auto& e = r.episode;
    const auto it = prefix.find(e.solver);
    if (it == prefix.end()) labels.push_back(e.solver);
    else labels.push_back(e.solver + " @" + (e.model_hash.empty() ? std::string("no-model") : e.model_hash.substr(0, it->second)));
  }
  return labels;
}

std::vector<FamilySummary> summarize_results(const std::vector<eval::SuiteRecord>& rows) {
  const std::vector<std::string> labels = solver_labels(rows);
  std::vector<std::string> order;
  std::map<std::string, std::vector<eval::EpisodeRecord>> by_family;
  std::map<std::string, std::map<std::string, std::string>> models;  // family -> label -> model
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    auto [it, fresh] = by_family.try_emplace(r.family);
    if (fresh) order.push_back(r.family);
    // Aggregated under its label, so each (solver, model) is its own cell.
    it->second.push_back(r.episode);
    it->second.back().solver = labels[i];
    if (!r.episode.model_hash.empty()) models[r.family][labels[i]] = r.episode.model_hash;
  }
  std::vector<FamilySummary> out;
  for (const auto& name : order) {
    FamilySummary f;
    f.family = name;
    f.rows = eval::aggregate(by_family[name]);
    f.models = models[name];
    for (auto& row : f.rows) {
      // Another scheme's episodes are other instances: they get their own
      // solver label (own line, own colour), never a shared average.
      if (row.instance_scheme != kInstanceScheme) row.solver += " [" + row.instance_scheme + "]";
      if (std::find(f.solvers.begin(), f.solvers.end(), row.solver) == f.solvers.end()) f.solvers.push_back(row.solver);
      if (std::find(f.agents.begin(), f.agents.end(), row.agents) == f.agents.end()) f.agents.push_back(row.agents);
    }
    std::sort(f.solvers.begin(), f.solvers.end());
    std::sort(f.agents.begin(), f.agents.end());
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<FamilySummary> summarize_by_family(const std::vector<eval::SuiteRecord>& rows) {
  std::vector<FamilySummary> families = summarize_results(rows);
  std::sort(families.begin(), families.end(), [](const auto& a, const auto& b) { return a.family < b.family; });
  return families;
}

std::string summary_table(const std::vector<FamilySummary>& families) {
  std::vector<std::vector<std::string>> cells = {{"family", "solver", "agents", "episodes", "CSR", "ISR", "SoC", "makespan"}};
  for (const auto& f : families)
    for (const auto& g : f.rows)
      cells.push_back({f.family, g.solver, std::to_string(g.agents), std::to_string(g.episodes), pm(g.csr, 3), pm(g.isr, 3),
                       pm(g.soc, 1), pm(g.makespan, 1)});
  return eval::format_text_table(cells, "ll");
}

std::string summary_json(const std::vector<FamilySummary>& families) {
  nlohmann::json out = nlohmann::json::array();
  auto summary = [](const Summary& s) { return nlohmann::json{{"mean", s.mean}, {"ci95", s.ci95}}; };
  auto csr = [&](const Summary& s) {  // also its Wilson score interval, inside [0, 1]
    const Interval w = wilson_interval(s.mean, s.n);
    nlohmann::json j = summary(s);
    j["lo"] = w.lo;
    j["hi"] = w.hi;
    return j;
  };
  for (const auto& f : families)
    for (const auto& g : f.rows)
      out.push_back({{"family", f.family}, {"solver", g.solver}, {"instance_scheme", g.instance_scheme},
                     {"agents", g.agents}, {"episodes", g.episodes},
                     {"csr", csr(g.csr)}, {"isr", summary(g.isr)}, {"soc", summary(g.soc)},
                     {"makespan", summary(g.makespan)}});
  return out.dump(2) + "\n";
}

std::string summary_csv(const std::vector<FamilySummary>& families) {
  std::string out =
      "family,solver,agents,episodes,skipped,csr,csr_ci95,isr,isr_ci95,soc,soc_ci95,makespan,makespan_ci95,wall_ms,wall_ms_ci95,"
      "instance_scheme,csr_lo,csr_hi\n";
  char buf[512];
  for (const auto& f : families)
    for (const auto& r : f.rows) {
      std::snprintf(buf, sizeof buf, ",%d,%d,%d,%.4f,%.4f,%.4f,%.4f,%.2f,%.2f,%.3f,%.3f,%.3f,%.3f,", r.agents, r.episodes,
                    r.skipped, r.csr.mean, r.csr.ci95, r.isr.mean, r.isr.ci95, r.soc.mean, r.soc.ci95, r.makespan.mean,
                    r.makespan.ci95, r.wall_ms.mean, r.wall_ms.ci95);
      const Interval w = wilson_interval(r.csr.mean, r.csr.n);
      char wilson[64];
      std::snprintf(wilson, sizeof wilson, ",%.4f,%.4f", w.lo, w.hi);
      out += csv_field(f.family) + "," + csv_field(r.solver) + buf + csv_field(r.instance_scheme) + wilson + "\n";
    }
  return out;
}

std::string episodes_csv(const std::vector<eval::SuiteRecord>& rows) {
  std::string out =
      "suite,family,solver,map,map_hash,agents,seed,max_steps,csr,isr,soc,makespan,steps,wall_ms,skipped,instance_scheme,"
      "model_hash\n";
  char buf[512];
  for (const auto& r : rows) {
    const eval::EpisodeRecord& e = r.episode;
    std::snprintf(buf, sizeof buf, ",%016llx,%d,%llu,%d,%g,%g,%ld,%d,%d,%.3f,%d,", static_cast<unsigned long long>(e.map_hash),
                  e.agents, static_cast<unsigned long long>(e.seed), e.max_steps, e.metrics.csr, e.metrics.isr, e.metrics.soc,
                  e.metrics.makespan, e.metrics.steps, e.metrics.wall_ms, e.error.empty() ? 0 : 1);
    out += csv_field(r.suite) + "," + csv_field(r.family) + "," + csv_field(e.solver) + "," + csv_field(e.map_name) + buf +
           csv_field(e.instance_scheme) + "," + csv_field(e.model_hash) + "\n";
  }
  return out;
}

}  // namespace mapfw::report
