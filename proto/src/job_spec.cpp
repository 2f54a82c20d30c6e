#include "mapfw/proto/job_spec.hpp"

#include <algorithm>
#include <charconv>
#include <limits>
#include <filesystem>
#include <sstream>

#include "mapfw/core/errors.hpp"
#include "mapfw/core/generators.hpp"
#include "mapfw/core/limits.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/core/scen_io.hpp"

namespace mapfw::service {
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

void require_map_cells(const JobMaps& maps, const std::string& field) {
  int64_t cells = 0;
  for (const MapSpec& m : maps.maps) cells += m.grid.size();
  require(cells <= kMaxTotalCells, field, "the maps hold " + std::to_string(cells) + " cells, more than the " +
                                            std::to_string(kMaxTotalCells) + " one job may hold");
}

}  // namespace

v1::JobSpec with_defaults(v1::JobSpec spec) {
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

}  // namespace mapfw::service
