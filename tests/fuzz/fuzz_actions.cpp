// Joint-action files (`mapfw replay`'s input, read_joint_actions): the first
// byte picks the agent count (1-16), the rest is the file.
#include "cli_util.hpp"
#include "fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const int agents = 1 + data[0] % 16;
  const std::string path = mapfw::fuzz::as_file(mapfw::fuzz::text_of(data + 1, size - 1), ".actions");
  mapfw::fuzz::refusals_allowed([&] { (void)mapfw::app::read_joint_actions(path, agents); });
  return 0;
}
