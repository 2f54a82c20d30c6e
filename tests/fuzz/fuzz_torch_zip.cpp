// torch.save archives as `mapfw model import` reads them (interop::TorchFile::read: the ZIP
// directory, entry overlap and CRC checks, the version and byte order entries, the pickle),
// then every tensor reachable from the root widened to float32 (TorchFile::floats), and the
// archive through both importers (the state dict checked whole before any Weights is built).
#include <unordered_set>
#include <vector>

#include "fuzz_target.hpp"
#include "mapfw/interop/checkpoint.hpp"
#include "mapfw/interop/torch_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mapfw::fuzz::as_file(mapfw::fuzz::text_of(data, size), ".pt");
  mapfw::fuzz::refusals_allowed([&] {
    const auto file = mapfw::interop::TorchFile::read(path);
    // The tree may share values (the memo): each is visited once.
    std::vector<const mapfw::interop::PyValue*> todo{&file.root()};
    std::unordered_set<const mapfw::interop::PyValue*> seen;
    while (!todo.empty()) {
      const auto* v = todo.back();
      todo.pop_back();
      if (!seen.insert(v).second) continue;
      if (v->kind == mapfw::interop::PyValue::Kind::Tensor) file.floats(v->tensor, "fuzz");
      for (const auto& x : v->items) todo.push_back(x.get());
      for (const auto& [k, x] : v->dict) {
        todo.push_back(k.get());
        todo.push_back(x.get());
      }
    }
  });
  for (const auto format : {mapfw::interop::CheckpointFormat::MapfGpt, mapfw::interop::CheckpointFormat::MapfWorld})
    mapfw::fuzz::refusals_allowed([&] { (void)mapfw::interop::import_checkpoint(path, format); });
  return 0;
}
