// Arrow IPC files (arrow::FileReader: magic, footer FlatBuffer, schema, every record batch's
// metadata and block), then every batch read and checked (read_batch), as `mapfw train` reads
// a dataset; and the schema's description, as messages print it.
#include "fuzz_target.hpp"
#include "mapfw/arrow/ipc.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mapfw::fuzz::as_file(mapfw::fuzz::text_of(data, size), ".arrow");
  mapfw::fuzz::refusals_allowed([&] {
    const mapfw::arrow::FileReader reader(path);
    (void)mapfw::arrow::describe(reader.schema());
    (void)reader.rows();
    for (size_t b = 0; b < reader.batches(); ++b) (void)reader.read_batch(b);
  });
  return 0;
}
