// OSM extracts in OSM XML (read_features through libosmium's XML reader:
// nodes, ways, relations, multipolygon assembly, tag rules, projection).
// PBF is left to libosmium's own fuzzing: its blobs are zlib-compressed,
// which mutation rarely gets through.
#include "fuzz_target.hpp"
#include "mapfw/osm/features.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mapfw::fuzz::as_file(mapfw::fuzz::text_of(data, size), ".osm");
  mapfw::fuzz::refusals_allowed([&] { (void)mapfw::osm::read_features(path, {}); });
  return 0;
}
