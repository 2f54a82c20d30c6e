// MovingAI .scen files (parse_scen).
#include <sstream>

#include "fuzz_target.hpp"
#include "mapfw/core/scen_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mapfw::fuzz::refusals_allowed([&] {
    std::istringstream in{std::string(mapfw::fuzz::text_of(data, size))};
    (void)mapfw::parse_scen(in, "fuzz.scen");
  });
  return 0;
}
