// Arrow dataset manifests (train.json, val.json) through the strict JSON reader and the
// manifest's field checks (arrow::read_manifest), as `mapfw train --shards FILE.json` reads
// them. The files they name do not exist beside the input: most inputs end in that refusal
// once the JSON and the fields are through.
#include "fuzz_target.hpp"
#include "mapfw/arrow/trainer_schemas.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mapfw::fuzz::as_file(mapfw::fuzz::text_of(data, size), ".json");
  mapfw::fuzz::refusals_allowed([&] { (void)mapfw::arrow::read_manifest(path); });
  return 0;
}
