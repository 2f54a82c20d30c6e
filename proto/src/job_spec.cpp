#include "mapfw/proto/job_spec.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>
#include <string_view>

#include "mapfw/core/errors.hpp"
#include "mapfw/core/generators.hpp"
#include "mapfw/core/limits.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/core/scen_io.hpp"
#include "mapfw/core/solver_name.hpp"

namespace mapfw::proto {
namespace {

// Bounds that keep one job's bookkeeping small enough for one coordinator (and
// every worker, which holds the job's maps too); docs/service.md lists them.
// Maps, agents, horizon, episodes and map cells share core's limits (limits.hpp).
constexpr int kMaxAgentCounts = 1000;  // entries in `agents`
constexpr int kMaxSeeds = kMaxListEntries;
constexpr int kMaxSolvers = 64;
constexpr int kMaxParams = 16;
constexpr int kMaxShardSize = 100000;
constexpr int kMaxAttempts = 100;
constexpr int64_t kMaxShards = 1000000;        // rows the coordinator inserts for one job
constexpr double kMaxTimeLimitS = 3600;        // a planning budget per instance
constexpr int kMaxTimeLimitMs = 3600 * 1000;
constexpr size_t kMaxNameBytes = 256;          // job, solver and parameter names

std::string indexed(const std::string& field, int i) { return field + "[" + std::to_string(i) + "]"; }

void require(bool ok, const std::string& field, const std::string& message) {
  if (!ok) throw SpecError(field, message);
}

// The episode and shard counts of `map_count` maps, refused beyond the limits.
void require_job_size(const v1::JobSpec& spec, int64_t map_count) {
  const int64_t episodes = episode_count(spec, static_cast<size_t>(map_count));
  require(episodes <= kMaxEpisodes, "agents",
          "the job has " + (episodes == std::numeric_limits<int64_t>::max() ? std::string("more than 2^63") : std::to_string(episodes)) +
              " episodes (maps x agents x seeds x solvers), more than " + std::to_string(kMaxEpisodes));
  const int64_t shards = (episodes + spec.shard_size() - 1) / spec.shard_size();
  require(shards <= kMaxShards, "shard_size",
          std::to_string(episodes) + " episodes in shards of " + std::to_string(spec.shard_size()) + " make " +
              std::to_string(shards) + " shards, more than " + std::to_string(kMaxShards) + ": use larger shards");
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// One map file of a MapSet: a `.map` adds one map named after the file stem, a
// `.yaml` adds each of its maps. Parse errors name the field and the file line.
void parse_map_file(const v1::MapFile& file, const std::string& field, JobMaps& out) {
  require(!file.name().empty(), field + ".name", "a map file needs a name (its extension picks the format)");
  std::istringstream in(file.content());
  try {
    if (ends_with(file.name(), ".map")) {
      MapSpec spec;
      spec.name = std::filesystem::path(file.name()).stem().string();
      spec.grid = parse_movingai_map(in, file.name());
      out.maps.push_back(std::move(spec));
    } else if (ends_with(file.name(), ".yaml") || ends_with(file.name(), ".yml")) {
      auto maps = parse_maps_yaml(in, file.name());
      require(!maps.empty(), field + ".content", file.name() + " holds no map");
      for (auto& m : maps) out.maps.push_back(std::move(m));
    } else {
      throw SpecError(field + ".name", "'" + file.name() + "' is neither a .map nor a maps .yaml file");
    }
  } catch (const InputError& e) {
    throw SpecError(field + ".content", e.what());
  }
}

// The maps a file holds, counted without parsing them: one for a .map; for a maps.yaml, its
// top-level keys (lines that start in column 0 with neither a comment nor a list item).
int64_t maps_in(const v1::MapFile& file) {
  if (!ends_with(file.name(), ".yaml") && !ends_with(file.name(), ".yml")) return 1;
  int64_t keys = 0;
  const std::string& text = file.content();
  for (size_t at = 0; at < text.size();) {
    const size_t end = std::min(text.find('\n', at), text.size());
    const char first = text[at];
    if (end > at && first != ' ' && first != '\t' && first != '#' && first != '-' && first != '\r' &&
        text.find(':', at) < end)
      ++keys;
    at = end + 1;
  }
  return keys;
}

void require_map_cells(const JobMaps& maps, const std::string& field) {
  int64_t cells = 0;
  for (const MapSpec& m : maps.maps) cells += m.grid.size();
  require(cells <= kMaxTotalCells, field, "the maps hold " + std::to_string(cells) + " cells, more than the " +
                                            std::to_string(kMaxTotalCells) + " one job may hold");
}

// A whole number of milliseconds in [1, kMaxTimeLimitMs], as the legacy per-solver parameter holds it.
std::optional<int> parse_budget_ms(const std::string& value) {
  int parsed = 0;
  const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), parsed);
  if (value.empty() || ec != std::errc() || end != value.data() + value.size()) return std::nullopt;
  if (parsed < 1 || parsed > kMaxTimeLimitMs) return std::nullopt;
  return parsed;
}

// The legacy seconds in milliseconds (rounded, at least 1): none unless finite and in (0, kMaxTimeLimitS].
std::optional<int> seconds_to_ms(double s) {
  if (!(s > 0 && s <= kMaxTimeLimitS)) return std::nullopt;  // NaN fails too
  return std::max(1, static_cast<int>(std::lround(s * 1000.0)));
}

// What the older budget fields of a spec say. Before time_limit_ms, a job's budget travelled
// twice: the job's `time_limit_s` (a double) and each solver's params["time_limit_ms"] (a
// string) that overrode it for that solver; datagen read only the seconds. They fold into one
// budget when every place that read a budget reads the same value, as the old worker read them.
struct LegacyBudget {
  bool present = false;    // time_limit_s or some solver parameter is set
  bool malformed = false;  // one of them is out of range or not a number (validate_job_spec says which)
  int ms = 0;              // the one budget they name with time_limit_ms (0: the solvers' default)
  std::string field, problem;  // set when they name two budgets: the field that disagrees, and why
};

LegacyBudget legacy_budget(const v1::JobSpec& spec) {
  LegacyBudget b;
  struct Named {
    int ms;
    std::string field;
  };
  std::vector<Named> budgets;
  if (spec.time_limit_ms() != 0) budgets.push_back({spec.time_limit_ms(), "time_limit_ms"});
  bool some_solver_without_param = spec.solvers_size() == 0;
  for (int i = 0; i < spec.solvers_size(); ++i) {
    const auto& params = spec.solvers(i).params();
    if (params.empty()) {
      some_solver_without_param = true;
      continue;
    }
    b.present = true;
    const auto it = params.find("time_limit_ms");
    const auto ms = it == params.end() ? std::nullopt : parse_budget_ms(it->second);
    if (params.size() != 1 || !ms) {
      b.malformed = true;
      continue;
    }
    // Datagen never read a solver's parameter: dropping it changes nothing.
    if (spec.kind() != v1::DATAGEN) budgets.push_back({*ms, indexed("solvers", i) + ".params.time_limit_ms"});
  }
  if (spec.time_limit_s() != 0) {  // NaN too
    b.present = true;
    const auto ms = seconds_to_ms(spec.time_limit_s());
    if (!ms) b.malformed = true;
    // The seconds reached the solvers without a parameter of their own, and datagen.
    // Listed in the spec's field order (after time_limit_ms, before the solvers), so a
    // refusal names the solver parameter that disagrees with the job's seconds.
    else if (spec.kind() == v1::DATAGEN || some_solver_without_param)
      budgets.insert(budgets.begin() + (spec.time_limit_ms() != 0 ? 1 : 0), {*ms, "time_limit_s"});
  }
  if (!budgets.empty()) b.ms = budgets.front().ms;
  for (const Named& n : budgets)
    if (n.ms != b.ms) {
      b.field = n.field;
      b.problem = "a budget of " + std::to_string(n.ms) + " ms, but " + budgets.front().field + " gives " +
                  std::to_string(b.ms) + " ms: a job has one budget, time_limit_ms (time_limit_s and the per-solver "
                  "parameter time_limit_ms are only read from older specs, when they agree)";
      break;
    }
  return b;
}

}  // namespace

v1::JobSpec with_defaults(v1::JobSpec spec) {
  // Older specs (stored jobs, JSON files) carry the budget in the legacy fields: folded into
  // time_limit_ms when they name one budget; otherwise left for validate_job_spec to refuse.
  if (const LegacyBudget b = legacy_budget(spec); b.present && !b.malformed && b.problem.empty()) {
    spec.set_time_limit_ms(b.ms);
    spec.clear_time_limit_s();
    for (auto& solver : *spec.mutable_solvers()) solver.mutable_params()->clear();
  }
  if (spec.spec_version() == 0) spec.set_spec_version(kSpecVersion);
  if (spec.horizon() == 0) spec.set_horizon(128);
  if (spec.shard_size() == 0) spec.set_shard_size(16);
  if (spec.max_attempts() == 0) spec.set_max_attempts(3);
  if (spec.seeds_size() == 0) spec.add_seeds(0);
  if (spec.instances().has_files() && spec.instances().files().family().empty())
    spec.mutable_instances()->mutable_files()->set_family("custom");
  return spec;
}

JobMaps load_job_maps(const v1::JobSpec& spec) {
  JobMaps out;
  const auto& src = spec.instances();
  if (src.has_generated()) {
    const auto& g = src.generated();
    const auto& families = generator_families();
    require(std::find(families.begin(), families.end(), g.family()) != families.end(),
            "instances.generated.family", "unknown family '" + g.family() + "'");
    require(g.count() >= 1 && g.count() <= kMaxMaps, "instances.generated.count",
            "must be in [1, " + std::to_string(kMaxMaps) + "], got " + std::to_string(g.count()));
    out.family = g.family();
    // The memory the maps take is bounded before they are made: a family's maps have (nearly)
    // the size of its first one, and the exact total is checked again below.
    const int64_t first_cells = generate_family(g.family(), 1, g.seed()).front().grid.size();
    const int64_t planned = g.family() == "warehouse" ? 1 : g.count();
    require(first_cells * planned <= kMaxTotalCells, "instances.generated.count",
            std::to_string(planned) + " maps of about " + std::to_string(first_cells) + " cells are more than the " +
                std::to_string(kMaxTotalCells) + " cells one job may hold");
    out.maps = generate_family(g.family(), g.count(), g.seed());
    require_map_cells(out, "instances.generated.count");
    return out;
  }
  require(src.has_files(), "instances", "set either instances.generated or instances.files");
  const auto& files = src.files();
  out.family = files.family().empty() ? "custom" : files.family();
  require(files.maps_size() > 0, "instances.files.maps", "no map file given");
  // Counted before any is parsed: a spec of 250,000 maps was once refused only after all were.
  int64_t declared = 0;
  for (const auto& f : files.maps()) declared += maps_in(f);
  require(declared <= kMaxMaps, "instances.files.maps",
          std::to_string(declared) + " maps, more than the " + std::to_string(kMaxMaps) + " one job may hold");
  for (int i = 0; i < files.maps_size(); ++i) parse_map_file(files.maps(i), indexed("instances.files.maps", i), out);
  require(static_cast<int>(out.maps.size()) <= kMaxMaps, "instances.files.maps", "too many maps");
  require_map_cells(out, "instances.files.maps");
  for (int i = 0; i < files.scens_size(); ++i) {
    const auto& scen = files.scens(i);
    const std::string field = indexed("instances.files.scens", i);
    auto it = std::find_if(out.maps.begin(), out.maps.end(), [&](const MapSpec& m) { return m.name == scen.map_name(); });
    require(it != out.maps.end(), field + ".map_name", "no map called '" + scen.map_name() + "' in the job");
    std::istringstream in(scen.content());
    try {
      const auto rows = parse_scen(in, scen.map_name() + ".scen");
      const Instance inst = instance_from_scen(it->grid, rows, static_cast<int>(rows.size()), scen.map_name() + ".scen");
      it->fixed_starts = inst.starts;
      it->fixed_targets = inst.goals;
    } catch (const InputError& e) {
      throw SpecError(field + ".content", e.what());
    }
  }
  return out;
}

JobMaps validate_job_spec(const v1::JobSpec& spec, const std::function<bool(const std::string&)>& solver_known) {
  require(spec.spec_version() >= 1 && spec.spec_version() <= kSpecVersion, "spec_version",
          "unsupported version " + std::to_string(spec.spec_version()) + " (this build reads " +
              std::to_string(kSpecVersion) + ")");
  require(spec.kind() == v1::EVAL || spec.kind() == v1::DATAGEN, "kind", "must be EVAL or DATAGEN");
  require(spec.name().size() <= kMaxNameBytes, "name", "longer than " + std::to_string(kMaxNameBytes) + " bytes");
  require(spec.agents_size() > 0, "agents", "give at least one agent count");
  require(spec.agents_size() <= kMaxAgentCounts, "agents",
          "give at most " + std::to_string(kMaxAgentCounts) + " agent counts, got " + std::to_string(spec.agents_size()));
  for (int i = 0; i < spec.agents_size(); ++i)
    require(spec.agents(i) >= 1 && spec.agents(i) <= kMaxAgents, indexed("agents", i),
            "must be in [1, " + std::to_string(kMaxAgents) + "], got " + std::to_string(spec.agents(i)));
  require(spec.seeds_size() >= 1 && spec.seeds_size() <= kMaxSeeds, "seeds",
          "give between 1 and " + std::to_string(kMaxSeeds) + " seeds");
  require(spec.horizon() >= 1 && spec.horizon() <= kMaxHorizon, "horizon",
          "must be in [1, " + std::to_string(kMaxHorizon) + "], got " + std::to_string(spec.horizon()));
  require(spec.shard_size() >= 1 && spec.shard_size() <= kMaxShardSize, "shard_size",
          "must be in [1, " + std::to_string(kMaxShardSize) + "], got " + std::to_string(spec.shard_size()));
  require(spec.max_attempts() >= 1 && spec.max_attempts() <= kMaxAttempts, "max_attempts",
          "must be in [1, " + std::to_string(kMaxAttempts) + "], got " + std::to_string(spec.max_attempts()));
  // NaN and infinity fail the comparison too.
  require(spec.time_limit_s() >= 0 && spec.time_limit_s() <= kMaxTimeLimitS, "time_limit_s",
          "must be a number of seconds in [0, " + std::to_string(static_cast<int>(kMaxTimeLimitS)) + "]");
  require(spec.time_limit_ms() >= 0 && spec.time_limit_ms() <= kMaxTimeLimitMs, "time_limit_ms",
          "must be a whole number of milliseconds in [0, " + std::to_string(kMaxTimeLimitMs) + "], got " +
              std::to_string(spec.time_limit_ms()));
  require(spec.precision().empty() || spec.precision() == "fp32" || spec.precision() == "bf16" || spec.precision() == "int8",
          "precision", "'" + spec.precision().substr(0, 32) + "' is not fp32, bf16 or int8");
  if (spec.kind() == v1::EVAL) require(spec.solvers_size() > 0, "solvers", "an eval job needs at least one solver");
  require(spec.solvers_size() <= kMaxSolvers, "solvers",
          "give at most " + std::to_string(kMaxSolvers) + " solvers, got " + std::to_string(spec.solvers_size()));
  for (int i = 0; i < spec.solvers_size(); ++i) {
    const auto& s = spec.solvers(i);
    require(!s.name().empty(), indexed("solvers", i) + ".name", "empty solver name");
    require(s.name().size() <= kMaxNameBytes, indexed("solvers", i) + ".name", "longer than " + std::to_string(kMaxNameBytes) + " bytes");
    if (solver_known) require(solver_known(s.name()), indexed("solvers", i) + ".name", "unknown solver '" + s.name() + "'");
    require(s.model_hash().empty() || is_model_hash(s.model_hash()), indexed("solvers", i) + ".model_hash",
            "must be a sha256 in 64 lower-case hex digits");
    require(s.params_size() <= kMaxParams, indexed("solvers", i) + ".params", "too many parameters");
    for (const auto& [key, value] : s.params()) {
      const std::string field = indexed("solvers", i) + ".params." + key.substr(0, kMaxNameBytes);
      require(key == "time_limit_ms", field, "unknown parameter (known: time_limit_ms)");
      int parsed = 0;
      const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), parsed);
      require(!value.empty() && ec == std::errc() && end == value.data() + value.size(), field,
              "'" + value.substr(0, 32) + "' is not a whole number of milliseconds");
      require(parsed > 0 && parsed <= kMaxTimeLimitMs, field, "must be in [1, " + std::to_string(kMaxTimeLimitMs) + "]");
    }
  }
  // Well-formed legacy budgets that name two different budgets cannot become one.
  if (const LegacyBudget b = legacy_budget(spec); !b.problem.empty()) throw SpecError(b.field, b.problem);
  // Sizes are checked from the counts before any map is generated or parsed...
  const auto& src = spec.instances();
  if (src.has_generated())
    require_job_size(spec, src.generated().family() == "warehouse" ? 1 : std::max(1, src.generated().count()));
  else if (src.has_files())
    require_job_size(spec, std::max(1, src.files().maps_size()));  // a .yaml holds one map or more
  JobMaps maps = load_job_maps(spec);
  // ...and again with the maps the files hold.
  require_job_size(spec, static_cast<int64_t>(maps.maps.size()));
  // The largest agent count must fit every map (instances are nested, so the
  // largest one covers the smaller ones).
  const int max_agents = *std::max_element(spec.agents().begin(), spec.agents().end());
  for (size_t m = 0; m < maps.maps.size(); ++m) {
    try {
      episode_instance(maps, EpisodeKey{static_cast<int>(m), max_agents, spec.seeds(0), 0});
    } catch (const std::exception& e) {
      throw SpecError("agents", std::to_string(max_agents) + " agents do not fit map '" + maps.maps[m].name +
                                    "': " + e.what());
    }
  }
  return maps;
}

bool solver_takes_model(const std::string& solver) { return parse_model_solver_name(solver).name.has_value(); }

bool is_model_hash(const std::string& s) {
  return s.size() == 64 && std::all_of(s.begin(), s.end(), [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

void check_episode_range(const v1::JobSpec& spec, size_t map_count, int64_t first, int64_t count) {
  const int64_t total = episode_count(spec, map_count);
  if (first < 0 || count < 1 || first > total || count > total - first)
    throw SpecError("lease", "episodes [" + std::to_string(first) + ", " + std::to_string(first) + " + " +
                                 std::to_string(count) + ") are not inside the job's " + std::to_string(total) + " episodes");
}

EpisodeGrid episode_grid(const v1::JobSpec& spec, size_t map_count) {
  // A datagen job without solvers still has one episode per (map, agents, seed).
  return {static_cast<int64_t>(map_count), spec.agents_size(), spec.seeds_size(), std::max(1, spec.solvers_size())};
}

int64_t episode_count(const v1::JobSpec& spec, size_t map_count) { return episode_grid(spec, map_count).count(); }

EpisodePlace episode_place(const v1::JobSpec& spec, int64_t index) {
  // The map axis is the slowest, so its size is not needed to find a place.
  return episode_grid(spec, 0).at(index);
}

EpisodeKey episode_key(const v1::JobSpec& spec, int64_t index) {
  const EpisodePlace p = episode_place(spec, index);
  EpisodeKey key;
  key.map = static_cast<int>(p.map);
  key.agents = spec.agents(static_cast<int>(p.agent));
  key.seed = spec.seeds(static_cast<int>(p.seed));
  key.solver = static_cast<int>(p.solver);
  return key;
}

Instance episode_instance(const JobMaps& maps, const EpisodeKey& key) {
  return make_instance(maps.maps.at(key.map), key.agents, key.seed);
}

const char* job_kind_name(v1::JobKind kind) {
  switch (kind) {
    case v1::EVAL: return "eval";
    case v1::DATAGEN: return "datagen";
    default: return "unspecified";
  }
}

const char* job_state_name(v1::JobState state) {
  switch (state) {
    case v1::QUEUED: return "queued";
    case v1::RUNNING: return "running";
    case v1::DONE: return "done";
    case v1::FAILED: return "failed";
    case v1::CANCELLED: return "cancelled";
    default: return "unspecified";
  }
}

}  // namespace mapfw::proto
