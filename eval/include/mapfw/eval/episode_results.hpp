#pragma once
// One episode's result, the one record every results user shares: `mapfw eval` (in-process or
// through the service, whose rows proto::to_episode_record converts), its `--out` file, and what
// `mapfw results` and `mapfw report` summarise; and the one JSON-lines codec of that file.
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "mapfw/core/instance.hpp"
#include "mapfw/core/metrics.hpp"

namespace mapfw::eval {

struct EpisodeRecord {
  std::string solver;
  std::string model_hash;  // MAPF-World solvers: the SHA-256 of the model's content (model_identity); else empty
  std::string map_name;
  uint64_t map_hash = 0;
  int agents = 0;
  uint64_t seed = 0;
  int max_steps = 0;
  // The draws that built the instance (core's kInstanceScheme); rows read back
  // without the field carry kLegacyInstanceScheme.
  std::string instance_scheme = kInstanceScheme;
  EpisodeMetrics metrics;
  std::string error;  // non-empty when the instance could not be built (the episode did not run)
  // MAPF-World solvers: the precision the engine ran ("fp32", "bf16", "int8"); else empty.
  // Written to JSON lines only when not fp32, so fp32 lines read as before.
  std::string precision;
};

// One episode of a suite run: the record plus where it belongs (family "" for a line
// written without a suite, `mapfw eval --json`).
struct SuiteRecord {
  std::string suite, family;
  EpisodeRecord episode;
};

// The JSON-lines format (docs/report.md): one object on one line, its fields in a fixed
// order, the numbers in fixed formats (csr and isr %g, wall_ms three decimals, map_hash 16
// hex digits) so that a rerun writes the same bytes. Strings of any length and content are
// escaped by the JSON library that reads them back; a line says only whether its episode
// was skipped ("skipped":true), not why.
std::string episode_json(const EpisodeRecord& record);
// episode_json() with "suite" and "family" in front: what `mapfw eval --out` writes.
std::string suite_record_json(const SuiteRecord& record);

// Reads lines of either kind (blank lines skipped). A line without instance_scheme was
// written before the field existed: kLegacyInstanceScheme. Throws InputError naming
// `source`, the line and the field for a malformed line.
std::vector<SuiteRecord> parse_results_jsonl(std::istream& in, const std::string& source);
std::vector<SuiteRecord> read_results_jsonl(const std::string& path);

}  // namespace mapfw::eval
