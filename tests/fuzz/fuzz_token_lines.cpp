// Observation token lines (interop::read_token_lines, `mapfw model forward --tokens`).
#include "fuzz_target.hpp"
#include "mapfw/interop/token_lines.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mapfw::fuzz::as_file(mapfw::fuzz::text_of(data, size), ".txt");
  mapfw::fuzz::refusals_allowed([&] { (void)mapfw::interop::read_token_lines(path); });
  return 0;
}
