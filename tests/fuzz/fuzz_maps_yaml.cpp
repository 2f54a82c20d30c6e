// maps.yaml files of POGEMA ASCII maps (parse_maps_yaml, which parses each block).
#include <sstream>

#include "fuzz_target.hpp"
#include "mapfw/core/map_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mapfw::fuzz::refusals_allowed([&] {
    std::istringstream in{std::string(mapfw::fuzz::text_of(data, size))};
    for (const auto& map : mapfw::parse_maps_yaml(in, "fuzz-maps.yaml")) (void)mapfw::to_pogema_ascii(map);
  });
  return 0;
}
