// Expert-data shard files (tokens::ShardReader: header, footer, index; then
// verify(), every block's CRC and content), as the coordinator's users and the
// trainer read them.
#include "fuzz_target.hpp"
#include "mapfw/tokens/shard.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mapfw::fuzz::as_file(mapfw::fuzz::text_of(data, size), ".shard");
  mapfw::fuzz::refusals_allowed([&] {
    const mapfw::tokens::ShardReader reader(path);
    reader.verify();
  });
  return 0;
}
