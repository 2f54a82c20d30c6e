#include "mapfw/report/paired.hpp"

#include <cstdio>
#include <map>
#include <set>
#include <stdexcept>
#include <tuple>

#include "mapfw/core/csv_field.hpp"
#include "mapfw/report/results.hpp"

namespace mapfw::report {

namespace {

// What makes two episodes the same instance; the solver and model are what differ.
using EpisodeKey = std::tuple<uint64_t, uint64_t, int, std::string>;  // map_hash, seed, max_steps, scheme
using CellKey = std::pair<size_t, int>;                               // family's order, agents
using CellEpisodes = std::map<EpisodeKey, const eval::EpisodeRecord*>;

std::string fixed(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

std::string signed_pm(const Summary& s) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%+.3f ± %.3f", s.mean, s.ci95);
  return buf;
}

}  // namespace

std::vector<PairedCell> compare_paired(const std::vector<eval::SuiteRecord>& rows, const std::string& label_a,
                                       const std::string& label_b) {
  if (label_a == label_b) throw std::invalid_argument("compare: both sides are '" + label_a + "'");
  const std::vector<std::string> labels = solver_labels(rows);
  std::vector<std::string> families;  // in order of first appearance
  std::map<CellKey, CellEpisodes> sides[2];  // A's and B's episodes, by cell
  std::set<std::string> all_labels;
  bool seen[2] = {false, false};
  for (size_t i = 0; i < rows.size(); ++i) {
    all_labels.insert(labels[i]);
    const int side = labels[i] == label_a ? 0 : labels[i] == label_b ? 1 : -1;
    if (side < 0) continue;
    seen[side] = true;
    const auto& r = rows[i];
    size_t family = 0;
    while (family < families.size() && families[family] != r.family) ++family;
    if (family == families.size()) families.push_back(r.family);
    const auto& e = r.episode;
    const EpisodeKey key{e.map_hash, e.seed, e.max_steps, e.instance_scheme};
    auto& slot = sides[side][{family, e.agents}];
    if (!slot.emplace(key, &e).second)
      throw std::invalid_argument("'" + labels[i] + "' ran one episode twice (family " + r.family + ", map " +
                                  e.map_name + ", " + std::to_string(e.agents) + " agents, seed " +
                                  std::to_string(e.seed) + "): give each run's results once");
  }
  for (int side = 0; side < 2; ++side) {
    if (seen[side]) continue;
    std::string known;
    for (const auto& l : all_labels) known += (known.empty() ? "" : ", ") + ("'" + l + "'");
    throw std::invalid_argument("no episode of '" + (side == 0 ? label_a : label_b) + "' in the results (labels: " +
                                known + ")");
  }
  std::set<CellKey> cells;
  for (const auto& s : sides)
    for (const auto& [key, episodes] : s) cells.insert(key);
  std::vector<PairedCell> out;
  for (const auto& key : cells) {
    PairedCell cell;
    cell.family = families[key.first];
    cell.agents = key.second;
    const auto& a = sides[0][key];
    const auto& b = sides[1][key];
    std::vector<double> isr, csr;
    double sum[4] = {0, 0, 0, 0};
    for (const auto& [episode, ea] : a) {
      const auto it = b.find(episode);
      if (it == b.end() || !ea->error.empty() || !it->second->error.empty()) {
        ++cell.unpaired;
        continue;
      }
      const auto& ma = ea->metrics;
      const auto& mb = it->second->metrics;
      isr.push_back(ma.isr - mb.isr);
      csr.push_back(ma.csr - mb.csr);
      sum[0] += ma.isr, sum[1] += mb.isr, sum[2] += ma.csr, sum[3] += mb.csr;
      if (ma.isr > mb.isr) ++cell.a_better;
      else if (ma.isr < mb.isr) ++cell.b_better;
      else ++cell.equal;
    }
    for (const auto& [episode, eb] : b)
      if (!a.count(episode)) ++cell.unpaired;
    cell.isr_diff = summarize(isr);
    cell.csr_diff = summarize(csr);
    if (const double n = static_cast<double>(isr.size()); n > 0) {
      cell.isr_a = sum[0] / n, cell.isr_b = sum[1] / n, cell.csr_a = sum[2] / n, cell.csr_b = sum[3] / n;
    }
    out.push_back(cell);
  }
  return out;
}

std::string paired_table(const std::vector<PairedCell>& cells, const std::string& label_a, const std::string& label_b) {
  std::string s = "A = " + label_a + ", B = " + label_b + "; differences A - B per episode, mean ± 95% interval\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-12s %6s %5s %8s %8s %16s %16s %14s\n", "family", "agents", "pairs", "ISR A",
                "ISR B", "ISR A-B", "CSR A-B", "A>B / = / A<B");
  s += line;
  for (const auto& c : cells) {
    const std::string wins =
        std::to_string(c.a_better) + " / " + std::to_string(c.equal) + " / " + std::to_string(c.b_better);
    std::snprintf(line, sizeof line, "%-12s %6d %5d %8s %8s %16s %16s %14s", c.family.c_str(), c.agents,
                  c.isr_diff.n, fixed(c.isr_a).c_str(), fixed(c.isr_b).c_str(), signed_pm(c.isr_diff).c_str(),
                  signed_pm(c.csr_diff).c_str(), wins.c_str());
    s += line;
    if (c.unpaired > 0) s += "  (" + std::to_string(c.unpaired) + " unpaired)";
    s += "\n";
  }
  return s;
}

std::string paired_csv_header() {
  return "a,b,family,agents,pairs,unpaired,isr_a,isr_b,isr_diff,isr_diff_ci95,csr_a,csr_b,csr_diff,csr_diff_ci95,"
         "a_better,equal,b_better\n";
}

std::string paired_csv(const std::vector<PairedCell>& cells, const std::string& label_a, const std::string& label_b) {
  std::string s;
  char line[512];
  for (const auto& c : cells) {
    std::snprintf(line, sizeof line, ",%d,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%d,%d\n", c.agents,
                  c.isr_diff.n, c.unpaired, c.isr_a, c.isr_b, c.isr_diff.mean, c.isr_diff.ci95, c.csr_a, c.csr_b,
                  c.csr_diff.mean, c.csr_diff.ci95, c.a_better, c.equal, c.b_better);
    s += csv_field(label_a) + "," + csv_field(label_b) + "," + csv_field(c.family) + line;
  }
  return s;
}

}  // namespace mapfw::report
