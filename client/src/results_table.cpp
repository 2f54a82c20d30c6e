#include "mapfw/client/results_table.hpp"

#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "mapfw/core/csv_field.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/sha256.hpp"

namespace mapfw::client {
namespace {

// A measured value rounded to `digits` decimals: the one number both the CSV and the JSON carry,
// written the same way in both (the JSON library's shortest form: 0.5, 1.0, 12.345).
double rounded(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return std::strtod(buf, nullptr);
}
std::string number(double v, int digits) { return nlohmann::json(rounded(v, digits)).dump(); }

// A row's instance scheme; empty (a worker older than the field) is the old one.
std::string scheme_of(const v1::EpisodeRow& r) {
  return r.instance_scheme().empty() ? std::string(kLegacyInstanceScheme) : r.instance_scheme();
}

}  // namespace

std::string rows_csv(const std::vector<v1::EpisodeRow>& rows) {
  std::ostringstream out;
  out << "episode,shard,family,map,map_hash,solver,model_hash,agents,seed,csr,isr,soc,makespan,steps,wall_ms,"
         "instance_scheme\n";
  for (const auto& r : rows)
    out << r.episode_index() << ',' << r.shard_index() << ',' << csv_field(r.family()) << ',' << csv_field(r.map_name())
        << ',' << r.map_hash() << ',' << csv_field(r.solver()) << ',' << r.model_hash() << ',' << r.agents() << ','
        << r.seed() << ',' << number(r.csr(), 6) << ',' << number(r.isr(), 6) << ',' << r.soc() << ',' << r.makespan()
        << ',' << r.steps() << ',' << number(r.wall_ms(), 3) << ',' << scheme_of(r) << '\n';
  return out.str();
}

std::string rows_json(const std::vector<v1::EpisodeRow>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : rows)
    out.push_back({{"episode", r.episode_index()}, {"shard", r.shard_index()}, {"family", r.family()},
                   {"map", r.map_name()}, {"map_hash", r.map_hash()}, {"solver", r.solver()},
                   {"model_hash", r.model_hash()}, {"agents", r.agents()}, {"seed", r.seed()}, {"csr", rounded(r.csr(), 6)},
                   {"isr", rounded(r.isr(), 6)}, {"soc", r.soc()}, {"makespan", r.makespan()}, {"steps", r.steps()},
                   {"wall_ms", rounded(r.wall_ms(), 3)}, {"instance_scheme", scheme_of(r)}});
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
         ". A model's name is a SHA-256 (of its content; rows written before 25 Dec 2026: of its weight file); a 16-hex-digit value is the FNV-1a checksum older "
         "in-process evaluations recorded (`mapfw model info FILE` prints both), so a query by SHA-256 misses these "
         "rows. They are left as they are.\n";
}

std::string partial_job_mark(const v1::JobStatus& status) {
  const int64_t done = status.episodes_done(), total = status.episodes_total();
  if (status.state() == v1::DONE && done >= total) return "";
  const char* state = status.state() == v1::CANCELLED ? "cancelled"
                      : status.state() == v1::FAILED  ? "failed"
                      : status.state() == v1::DONE    ? "done"
                      : status.state() == v1::RUNNING ? "running"
                                                      : "queued";
  char share[32];
  std::snprintf(share, sizeof share, "%.0f%%", total > 0 ? 100.0 * static_cast<double>(done) / static_cast<double>(total) : 0.0);
  return std::string(" [") + state + ": " + std::to_string(done) + " of " + std::to_string(total) + " episodes stored, " +
         share + "]";
}

}  // namespace mapfw::client
