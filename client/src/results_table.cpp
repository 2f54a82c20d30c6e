#include "mapfw/client/results_table.hpp"

#include <cstdio>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "mapfw/core/csv_field.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/sha256.hpp"

namespace mapfw::client {
namespace {

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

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
         ". A model's name is a SHA-256 (of its content; rows written before 25 Dec 2026: of its weight file); a 16-hex-digit value is the FNV-1a checksum older "
         "in-process evaluations recorded (`mapfw model info FILE` prints both), so a query by SHA-256 misses these "
         "rows. They are left as they are.\n";
}

}  // namespace mapfw::client
