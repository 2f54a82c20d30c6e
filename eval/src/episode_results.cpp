// The results JSON-lines codec: written field by field, read with nlohmann-json.
#include "mapfw/eval/episode_results.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "mapfw/core/errors.hpp"

namespace mapfw::eval {

namespace {

using nlohmann::json;

// A string as a JSON literal, escaped by the library that reads it back, so any
// content round-trips. Invalid UTF-8 (a name from a file in another encoding)
// becomes U+FFFD instead of a line no JSON reader accepts.
std::string text(const std::string& s) { return json(s).dump(-1, ' ', false, json::error_handler_t::replace); }

// A number in its fixed printf format, however long the result.
template <class... Args>
std::string number(const char* format, Args... args) {
  const int size = std::snprintf(nullptr, 0, format, args...);
  std::string out(static_cast<size_t>(size), '\0');
  std::snprintf(out.data(), out.size() + 1, format, args...);
  return out;
}

// The fields of an episode, without the braces.
std::string episode_fields(const EpisodeRecord& r) {
  return "\"solver\":" + text(r.solver) + ",\"map\":" + text(r.map_name) + ",\"map_hash\":\"" +
         number("%016llx", static_cast<unsigned long long>(r.map_hash)) + "\",\"agents\":" + std::to_string(r.agents) +
         ",\"seed\":" + std::to_string(r.seed) + ",\"max_steps\":" + std::to_string(r.max_steps) +
         ",\"instance_scheme\":" + text(r.instance_scheme) + ",\"csr\":" + number("%g", r.metrics.csr) +
         ",\"isr\":" + number("%g", r.metrics.isr) + ",\"soc\":" + std::to_string(r.metrics.soc) +
         ",\"makespan\":" + std::to_string(r.metrics.makespan) + ",\"steps\":" + std::to_string(r.metrics.steps) +
         ",\"wall_ms\":" + number("%.3f", r.metrics.wall_ms) + ",\"model_hash\":" + text(r.model_hash) +
         (r.precision.empty() || r.precision == "fp32" ? "" : ",\"precision\":" + text(r.precision)) +
         (r.error.empty() ? "" : ",\"skipped\":true");
}

// A required field of the right type, else an InputError naming it.
template <class T>
T field(const json& j, const char* key, const std::string& source, int line) {
  const auto it = j.find(key);
  if (it == j.end()) throw InputError(source, line, std::string("missing field '") + key + "'");
  try {
    return it->get<T>();
  } catch (const json::exception&) {
    throw InputError(source, line, std::string("field '") + key + "' has the wrong type");
  }
}

std::string optional_string(const json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

}  // namespace

std::string episode_json(const EpisodeRecord& record) { return "{" + episode_fields(record) + "}"; }

std::string suite_record_json(const SuiteRecord& record) {
  return "{\"suite\":" + text(record.suite) + ",\"family\":" + text(record.family) + "," +
         episode_fields(record.episode) + "}";
}

std::vector<SuiteRecord> parse_results_jsonl(std::istream& in, const std::string& source) {
  std::vector<SuiteRecord> rows;
  std::string line_text;
  int line = 0;
  while (std::getline(in, line_text)) {
    ++line;
    if (line_text.find_first_not_of(" \t\r") == std::string::npos) continue;
    json j;
    try {
      j = json::parse(line_text);
    } catch (const json::parse_error& e) {
      throw InputError(source, line, std::string("not a JSON object: ") + e.what());
    }
    if (!j.is_object()) throw InputError(source, line, "not a JSON object");
    SuiteRecord r;
    r.suite = optional_string(j, "suite");
    r.family = optional_string(j, "family");
    EpisodeRecord& e = r.episode;
    e.solver = field<std::string>(j, "solver", source, line);
    e.model_hash = optional_string(j, "model_hash");
    e.precision = optional_string(j, "precision");
    if (e.precision.empty() && !e.model_hash.empty()) e.precision = "fp32";  // lines of fp32 runs omit it
    e.map_name = field<std::string>(j, "map", source, line);
    const std::string hash = optional_string(j, "map_hash");
    e.map_hash = hash.empty() ? 0 : std::strtoull(hash.c_str(), nullptr, 16);
    e.agents = field<int>(j, "agents", source, line);
    e.seed = field<uint64_t>(j, "seed", source, line);
    e.max_steps = field<int>(j, "max_steps", source, line);
    e.metrics.csr = field<double>(j, "csr", source, line);
    e.metrics.isr = field<double>(j, "isr", source, line);
    e.metrics.soc = field<long>(j, "soc", source, line);
    e.metrics.makespan = field<int>(j, "makespan", source, line);
    e.metrics.steps = field<int>(j, "steps", source, line);
    e.metrics.wall_ms = field<double>(j, "wall_ms", source, line);
    // Rows written before instances were drawn POGEMA's way have no scheme.
    const std::string scheme = optional_string(j, "instance_scheme");
    e.instance_scheme = scheme.empty() ? kLegacyInstanceScheme : scheme;
    if (j.value("skipped", false)) e.error = "skipped";
    rows.push_back(std::move(r));
  }
  return rows;
}

std::vector<SuiteRecord> read_results_jsonl(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open the results file");
  return parse_results_jsonl(in, path);
}

}  // namespace mapfw::eval
