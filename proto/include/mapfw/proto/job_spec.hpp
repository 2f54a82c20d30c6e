#pragma once
// What a job spec means, shared by the coordinator (validation, sharding), the
// workers (which episode is which) and the client (defaults): one place that
// turns a mapfw.v1.JobSpec into maps, instances and an episode enumeration.
//
// Episode enumeration (stable, part of the protocol): index =
//   ((map * |agents| + agents_i) * |seeds| + seed_i) * |solvers| + solver_i
// so consecutive episodes share a map and a shard needs few maps.
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "mapfw/core/episode_grid.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_spec.hpp"
#include "mapfw/v1/service.pb.h"

namespace mapfw::proto {

inline constexpr uint32_t kSpecVersion = 1;
// 2: a job's budget is JobSpec.time_limit_ms. The coordinator stores specs with the older
// budget fields folded into it, so a version-1 worker would read no budget at all and run
// with its default: it is refused at Register instead.
inline constexpr uint32_t kProtocolVersion = 2;
// Free texts a worker sends (its name, a failure's error): longer ones are refused
// by the coordinator, so a worker cuts its own before sending.
inline constexpr size_t kMaxNameTextBytes = 256;
inline constexpr size_t kMaxErrorTextBytes = 4096;

// A spec field that is wrong: `field` is its path, e.g. "agents[2]" or "instances.generated.family".
class SpecError : public std::invalid_argument {
 public:
  SpecError(std::string field, const std::string& message)
      : std::invalid_argument(field + ": " + message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

// Fills the defaults of unset fields (version 1, horizon 128, shard size 16, 3 attempts, seed 0),
// and reads an older spec's budget (time_limit_s, per-solver params["time_limit_ms"]) into the
// one budget field, time_limit_ms, when they name one budget (validate_job_spec refuses them,
// naming the field, when they do not). Every reader of a spec (coordinator, worker, client)
// calls it first, so the runners read only time_limit_ms.
v1::JobSpec with_defaults(v1::JobSpec spec);

// The maps of a job, in enumeration order. A map sent with a `.scen` carries
// the scenario's rows as fixed starts and targets, so core's make_instance
// (and with it every episode runner) takes its first k rows for k agents.
struct JobMaps {
  std::string family;
  std::vector<MapSpec> maps;
};
// Generates or parses the job's maps; throws SpecError naming the field.
JobMaps load_job_maps(const v1::JobSpec& spec);

// Throws SpecError unless `spec` (after with_defaults) is runnable: every field
// in range, maps parse, the largest agent count fits every map, and every
// solver is known to `solver_known` (when given). Returns the job's maps.
JobMaps validate_job_spec(const v1::JobSpec& spec, const std::function<bool(const std::string&)>& solver_known = {});

// Whether a solver of a job takes the job's model (its SolverSpec.model_hash): the
// protocol's rule, so a client attaches an uploaded model without knowing the model layer.
// True exactly for the names of core's MAPF-World solver grammar (core/solver_name.hpp,
// which the model layer and the solver registry parse with too), e.g. "mapfw-slow2",
// "fast+shield", "thinking:3"; a malformed one ("slow:x") takes none, and the coordinator
// refuses it as an unknown solver.
bool solver_takes_model(const std::string& solver);

// A model's name: its sha256 in 64 lower-case hex digits. Nothing else may name a
// file in a model cache or store (a hash from the wire could be "../x").
bool is_model_hash(const std::string& s);

// Throws SpecError("lease", ...) unless [first, first + count) is a non-empty range of
// the job's episodes: a worker checks what the coordinator asks before it runs anything.
void check_episode_range(const v1::JobSpec& spec, size_t map_count, int64_t first, int64_t count);

struct EpisodeKey {
  int map = 0;
  int agents = 0;
  uint64_t seed = 0;
  int solver = 0;  // index into spec.solvers (0 for datagen without solvers)
};
// A job's episodes are numbered by core's EpisodeGrid over its maps, agent counts, seeds and
// solvers (one solver axis position for a datagen job without solvers).
EpisodeGrid episode_grid(const v1::JobSpec& spec, size_t map_count);
int64_t episode_count(const v1::JobSpec& spec, size_t map_count);
// Episode `index`'s position on each axis, and (episode_key) the values at those positions.
EpisodePlace episode_place(const v1::JobSpec& spec, int64_t index);
EpisodeKey episode_key(const v1::JobSpec& spec, int64_t index);
// The instance of one episode (core's make_instance on the episode's map).
Instance episode_instance(const JobMaps& maps, const EpisodeKey& key);

const char* job_kind_name(v1::JobKind kind);
const char* job_state_name(v1::JobState state);

}  // namespace mapfw::proto
