#pragma once
// A torch.save file (a ZIP archive: <archive>/data.pkl, <archive>/data/<key>
// storages, <archive>/version) read into a pickle tree, and written back.
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "mapfw/interop/pickle.hpp"
#include "mapfw/interop/zip_store.hpp"

namespace mapfw::interop {

class TorchFile {
 public:
  // Reads and checks the archive; throws mapfw::InputError naming the path
  // ("not a checkpoint: ...") when it is not a torch.save file.
  static TorchFile read(const std::string& path);

  const PyValue& root() const { return *root_; }
  const std::string& path() const { return zip_.source(); }
  uint64_t size() const { return size_; }  // the archive's bytes

  // Checks a tensor against the file without reading it: a dtype that is read, its storage
  // present and large enough, the view inside it (64-bit arithmetic). Returns the bytes the
  // view covers (elements x element size). Throws InputError naming `name`.
  uint64_t check(const PyTensor& t, const std::string& name) const;
  // The tensor's elements as float32 (float32 copied, float16 and bfloat16
  // widened exactly), row-major whatever its strides. Throws InputError naming
  // `name` for another dtype or a view outside its storage.
  std::vector<float> floats(const PyTensor& t, const std::string& name) const;
  // The raw bytes a tensor's storage entry holds (for sharing checks).
  std::string_view storage_bytes(const PyTensor& t, const std::string& name) const;

 private:
  TorchFile(ZipReader zip, std::string prefix, PyRef root, uint64_t size)
      : zip_(std::move(zip)), prefix_(std::move(prefix)), root_(std::move(root)), size_(size) {}
  ZipReader zip_;
  std::string prefix_;  // "<archive>/"
  PyRef root_;
  uint64_t size_ = 0;
};

// Writes a torch.save file: the pickle (data.pkl) and float32 storages by key.
// The archive's folder is "archive", as torch names it for a file object.
// Atomic (temporary file, then rename).
void write_torch_file(const std::string& path, const std::string& pickle,
                      const std::vector<std::pair<std::string, std::span<const float>>>& storages);

}  // namespace mapfw::interop
