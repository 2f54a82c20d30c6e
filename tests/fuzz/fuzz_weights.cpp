// Weight files (load_engine: read_weights and an engine on them), and one
// fast-path pass of an accepted model, as a worker runs a leased model. The
// last 8 bytes are replaced by the FNV-1a checksum of the rest first, so that
// mutations reach the header, config and tensor table checks instead of
// stopping at the checksum.
#include <vector>

#include "fuzz_target.hpp"
#include "mapfw/model/engine.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string bytes(mapfw::fuzz::text_of(data, size));
  if (bytes.size() >= 8) {
    const uint64_t sum = mapfw::model::fnv1a64(bytes.data(), bytes.size() - 8);
    for (int i = 0; i < 8; ++i) bytes[bytes.size() - 8 + static_cast<size_t>(i)] = static_cast<char>((sum >> (8 * i)) & 0xff);
  }
  const std::string path = mapfw::fuzz::as_file(bytes, ".mfw");
  mapfw::fuzz::refusals_allowed([&] {
    auto engine = mapfw::model::load_engine(path, {.threads = 1});
    std::vector<uint8_t> tokens(256, 0);
    std::vector<float> logits(5);
    engine->fast(tokens, logits);
  });
  return 0;
}
