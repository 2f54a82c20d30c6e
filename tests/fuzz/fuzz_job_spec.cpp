// Job specs as the coordinator receives them: JSON (`mapfw submit --spec`,
// when the input starts with '{') or the protobuf wire form (SubmitJob), then
// with_defaults and validate_job_spec with the solver registry, then the first
// and last episodes' keys and instances, as a worker enumerates a lease.
#include <google/protobuf/util/json_util.h>

#include "fuzz_target.hpp"
#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/proto/job_spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto text = mapfw::fuzz::text_of(data, size);
  mapfw::v1::JobSpec spec;
  if (!text.empty() && text.front() == '{') {
    if (!google::protobuf::util::JsonStringToMessage(std::string(text), &spec).ok()) return 0;
  } else if (!spec.ParseFromArray(data, static_cast<int>(size))) {
    return 0;
  }
  mapfw::fuzz::refusals_allowed<mapfw::proto::SpecError>([&] {
    spec = mapfw::proto::with_defaults(spec);
    const auto maps = mapfw::proto::validate_job_spec(spec, [](const std::string& n) { return mapfw::eval::solver_exists(n); });
    const int64_t episodes = mapfw::proto::episode_count(spec, maps.maps.size());
    if (episodes <= 0) std::abort();  // a valid job has episodes
    for (const int64_t e : {int64_t{0}, episodes - 1}) {
      const auto key = mapfw::proto::episode_key(spec, e);
      (void)mapfw::proto::episode_instance(maps, key);
    }
  });
  return 0;
}
