#include "mapfw/client/results_table.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "mapfw/proto/episode_row.hpp"
#include "mapfw/eval/text_table.hpp"
#include "mapfw/core/csv_field.hpp"
#include "mapfw/core/sha256.hpp"

namespace mapfw::client {
namespace {

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

std::string pm(const Summary& s, int digits) { return fixed(s.mean, digits) + " ± " + fixed(s.ci95, digits); }

// A row's instance scheme; empty (a worker older than the field) is the old one.
std::string scheme_of(const v1::EpisodeRow& r) {
  return r.instance_scheme().empty() ? std::string(kLegacyInstanceScheme) : r.instance_scheme();
}

}  // namespace

std::vector<report::FamilySummary> group_results(const std::vector<v1::EpisodeRow>& rows) {
  std::vector<eval::SuiteRecord> episodes;
  episodes.reserve(rows.size());
  for (const auto& r : rows) episodes.push_back(proto::to_suite_record(r, "", 0));
  auto families = report::summarize_results(episodes);
  std::sort(families.begin(), families.end(), [](const auto& a, const auto& b) { return a.family < b.family; });
  return families;
}

std::string format_table(const std::vector<report::FamilySummary>& groups) {
  std::vector<std::vector<std::string>> cells = {{"family", "solver", "agents", "episodes", "CSR", "ISR", "SoC", "makespan"}};
  for (const auto& f : groups)
    for (const auto& g : f.rows)
      cells.push_back({f.family, g.solver, std::to_string(g.agents), std::to_string(g.episodes), pm(g.csr, 3), pm(g.isr, 3),
                       pm(g.soc, 1), pm(g.makespan, 1)});
  return eval::format_text_table(cells, "ll");
}

std::string groups_csv(const std::vector<report::FamilySummary>& groups) { return report::summary_csv(groups); }

std::string groups_json(const std::vector<report::FamilySummary>& groups) {
  nlohmann::json out = nlohmann::json::array();
  auto summary = [](const Summary& s) { return nlohmann::json{{"mean", s.mean}, {"ci95", s.ci95}}; };
  for (const auto& f : groups)
    for (const auto& g : f.rows)
      out.push_back({{"family", f.family}, {"solver", g.solver}, {"instance_scheme", g.instance_scheme},
                     {"agents", g.agents}, {"episodes", g.episodes},
                     {"csr", summary(g.csr)}, {"isr", summary(g.isr)}, {"soc", summary(g.soc)},
                     {"makespan", summary(g.makespan)}});
  return out.dump(2) + "\n";
}

std::string rows_csv(const std::vector<v1::EpisodeRow>& rows) {
  std::ostringstream out;
  out << "episode,shard,family,map,map_hash,solver,model_hash,agents,seed,csr,isr,soc,makespan,steps,wall_ms,"
         "instance_scheme\n";
  for (const auto& r : rows)
    out << r.episode_index() << ',' << r.shard_index() << ',' << csv_field(r.family()) << ',' << csv_field(r.map_name())
        << ',' << r.map_hash() << ',' << csv_field(r.solver()) << ',' << r.model_hash() << ',' << r.agents() << ','
        << r.seed() << ',' << r.csr() << ',' << fixed(r.isr(), 6) << ',' << r.soc() << ',' << r.makespan() << ','
        << r.steps() << ',' << fixed(r.wall_ms(), 3) << ',' << scheme_of(r) << '\n';
  return out.str();
}

std::string rows_json(const std::vector<v1::EpisodeRow>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : rows)
    out.push_back({{"episode", r.episode_index()}, {"shard", r.shard_index()}, {"family", r.family()},
                   {"map", r.map_name()}, {"map_hash", r.map_hash()}, {"solver", r.solver()},
                   {"model_hash", r.model_hash()}, {"agents", r.agents()}, {"seed", r.seed()}, {"csr", r.csr()},
                   {"isr", r.isr()}, {"soc", r.soc()}, {"makespan", r.makespan()}, {"steps", r.steps()},
                   {"wall_ms", r.wall_ms()}, {"instance_scheme", scheme_of(r)}});
  return out.dump(1) + "\n";
}

std::string model_name_warning(const std::vector<v1::EpisodeRow>& rows) {
  std::map<std::string, int> others;  // model_hash -> rows
  for (const auto& r : rows)
    if (!r.model_hash().empty() && !is_sha256_hex(r.model_hash())) ++others[r.model_hash()];
  if (others.empty()) return "";
  int count = 0;
  std::string names;
  for (const auto& [name, n] : others) {
    count += n;
    names += (names.empty() ? "" : ", ") + name + " (" + std::to_string(n) + ")";
  }
  return "warning: " + std::to_string(count) + " row(s) name their model by something other than a SHA-256: " + names +
         ". A model's name is the SHA-256 of its weight file; a 16-hex-digit value is the FNV-1a checksum older "
         "in-process evaluations recorded (`mapfw model info FILE` prints both), so a query by SHA-256 misses these "
         "rows. They are left as they are.\n";
}

}  // namespace mapfw::client
