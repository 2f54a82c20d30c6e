#include "mapfw/client/results_table.hpp"

#include <cstdio>
#include <map>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

namespace mapfw::client {
namespace {

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

std::string pm(const Summary& s, int digits) { return fixed(s.mean, digits) + " ± " + fixed(s.ci95, digits); }

// CSV fields: quoted only when needed.
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

std::vector<ResultGroup> group_results(const std::vector<v1::EpisodeRow>& rows) {
  struct Acc {
    std::vector<double> csr, isr, soc, makespan;
  };
  std::map<std::tuple<std::string, std::string, int>, Acc> groups;
  for (const auto& r : rows) {
    Acc& a = groups[{r.family(), r.solver(), r.agents()}];
    a.csr.push_back(r.csr());
    a.isr.push_back(r.isr());
    a.soc.push_back(static_cast<double>(r.soc()));
    a.makespan.push_back(r.makespan());
  }
  std::vector<ResultGroup> out;
  for (const auto& [key, a] : groups) {
    ResultGroup g;
    std::tie(g.family, g.solver, g.agents) = key;
    g.episodes = static_cast<int>(a.csr.size());
    g.csr = summarize(a.csr);
    g.isr = summarize(a.isr);
    g.soc = summarize(a.soc);
    g.makespan = summarize(a.makespan);
    out.push_back(g);
  }
  return out;
}

std::string format_table(const std::vector<ResultGroup>& groups) {
  std::vector<std::vector<std::string>> cells = {{"family", "solver", "agents", "episodes", "CSR", "ISR", "SoC", "makespan"}};
  for (const auto& g : groups)
    cells.push_back({g.family, g.solver, std::to_string(g.agents), std::to_string(g.episodes), pm(g.csr, 3), pm(g.isr, 3),
                     pm(g.soc, 1), pm(g.makespan, 1)});
  std::vector<size_t> width(cells[0].size(), 0);
  // Column widths in characters (the ± sign is one character, two bytes).
  auto length = [](const std::string& s) {
    size_t n = 0;
    for (unsigned char c : s) n += (c & 0xC0) != 0x80;
    return n;
  };
  for (const auto& row : cells)
    for (size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], length(row[c]));
  std::ostringstream out;
  for (size_t r = 0; r < cells.size(); ++r) {
    for (size_t c = 0; c < cells[r].size(); ++c) {
      const size_t pad = width[c] - length(cells[r][c]);
      if (c >= 2) out << std::string(pad, ' ') << cells[r][c];  // numbers right-aligned
      else out << cells[r][c] << std::string(pad, ' ');
      out << (c + 1 < cells[r].size() ? "  " : "\n");
    }
  }
  return out.str();
}

std::string groups_csv(const std::vector<ResultGroup>& groups) {
  std::ostringstream out;
  out << "family,solver,agents,episodes,csr_mean,csr_ci95,isr_mean,isr_ci95,soc_mean,soc_ci95,makespan_mean,makespan_ci95\n";
  for (const auto& g : groups)
    out << csv_field(g.family) << ',' << csv_field(g.solver) << ',' << g.agents << ',' << g.episodes << ','
        << fixed(g.csr.mean, 6) << ',' << fixed(g.csr.ci95, 6) << ',' << fixed(g.isr.mean, 6) << ','
        << fixed(g.isr.ci95, 6) << ',' << fixed(g.soc.mean, 3) << ',' << fixed(g.soc.ci95, 3) << ','
        << fixed(g.makespan.mean, 3) << ',' << fixed(g.makespan.ci95, 3) << '\n';
  return out.str();
}

std::string groups_json(const std::vector<ResultGroup>& groups) {
  nlohmann::json out = nlohmann::json::array();
  auto summary = [](const Summary& s) { return nlohmann::json{{"mean", s.mean}, {"ci95", s.ci95}}; };
  for (const auto& g : groups)
    out.push_back({{"family", g.family}, {"solver", g.solver}, {"agents", g.agents}, {"episodes", g.episodes},
                   {"csr", summary(g.csr)}, {"isr", summary(g.isr)}, {"soc", summary(g.soc)},
                   {"makespan", summary(g.makespan)}});
  return out.dump(2) + "\n";
}

std::string rows_csv(const std::vector<v1::EpisodeRow>& rows) {
  std::ostringstream out;
  out << "episode,shard,family,map,map_hash,solver,model_hash,agents,seed,csr,isr,soc,makespan,steps,wall_ms\n";
  for (const auto& r : rows)
    out << r.episode_index() << ',' << r.shard_index() << ',' << csv_field(r.family()) << ',' << csv_field(r.map_name())
        << ',' << r.map_hash() << ',' << csv_field(r.solver()) << ',' << r.model_hash() << ',' << r.agents() << ','
        << r.seed() << ',' << r.csr() << ',' << fixed(r.isr(), 6) << ',' << r.soc() << ',' << r.makespan() << ','
        << r.steps() << ',' << fixed(r.wall_ms(), 3) << '\n';
  return out.str();
}

std::string rows_json(const std::vector<v1::EpisodeRow>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : rows)
    out.push_back({{"episode", r.episode_index()}, {"shard", r.shard_index()}, {"family", r.family()},
                   {"map", r.map_name()}, {"map_hash", r.map_hash()}, {"solver", r.solver()},
                   {"model_hash", r.model_hash()}, {"agents", r.agents()}, {"seed", r.seed()}, {"csr", r.csr()},
                   {"isr", r.isr()}, {"soc", r.soc()}, {"makespan", r.makespan()}, {"steps", r.steps()},
                   {"wall_ms", r.wall_ms()}});
  return out.dump(1) + "\n";
}

}  // namespace mapfw::client
