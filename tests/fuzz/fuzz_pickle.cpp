// The pickle subset of torch checkpoints (interop::read_pickle), on its own: the bytes of a
// data.pkl, without the ZIP around it, so mutations reach the opcodes directly.
#include "fuzz_target.hpp"
#include "mapfw/interop/pickle.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mapfw::fuzz::refusals_allowed([&] {
    const mapfw::interop::PyRef root = mapfw::interop::read_pickle(mapfw::fuzz::text_of(data, size), "fuzz.pkl");
    (void)root->type_name();
  });
  return 0;
}
