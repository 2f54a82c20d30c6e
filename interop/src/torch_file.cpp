// torch.save archives (torch_file.hpp).
#include "mapfw/interop/torch_file.hpp"

#include <bit>
#include <cstring>
#include <fstream>

#include "mapfw/core/atomic_file.hpp"
#include "mapfw/core/byte_io.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/foreign_text.hpp"

namespace mapfw::interop {

namespace {

int element_size(const std::string& storage_type) {
  static const std::map<std::string, int> sizes = {
      {"FloatStorage", 4}, {"HalfStorage", 2},  {"BFloat16Storage", 2}, {"DoubleStorage", 8}, {"LongStorage", 8},
      {"IntStorage", 4},   {"ShortStorage", 2}, {"CharStorage", 1},     {"ByteStorage", 1},   {"BoolStorage", 1},
      {"ComplexFloatStorage", 8}, {"ComplexDoubleStorage", 16}};
  auto it = sizes.find(storage_type);
  return it == sizes.end() ? 0 : it->second;
}

float half_to_float(uint16_t h) {
  const uint32_t sign = (h & 0x8000u) << 16, exp = (h >> 10) & 0x1f, man = h & 0x3ffu;
  uint32_t bits;
  if (exp == 0x1f) {
    bits = sign | 0x7f800000u | (man << 13);  // inf, nan
  } else if (exp != 0) {
    bits = sign | ((exp + 112) << 23) | (man << 13);
  } else if (man == 0) {
    bits = sign;
  } else {  // subnormal half: normalise
    int e = -1;
    uint32_t m = man;
    do {
      ++e;
      m <<= 1;
    } while (!(m & 0x400u));
    bits = sign | ((112 - e) << 23) | ((m & 0x3ffu) << 13);
  }
  return std::bit_cast<float>(bits);
}

}  // namespace

TorchFile TorchFile::read(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path, 0, "cannot open the checkpoint");
  const auto size = static_cast<std::streamoff>(in.tellg());
  in.seekg(0);
  std::string bytes(static_cast<size_t>(size), '\0');
  in.read(bytes.data(), size);
  if (!in) throw InputError(path, 0, "cannot read " + std::to_string(size) + " bytes");
  if (bytes.size() >= 2 && static_cast<uint8_t>(bytes[0]) == 0x80)
    throw InputError(path, 0,
                     "not a checkpoint in torch's ZIP format: this is a bare pickle (the legacy format torch wrote before "
                     "1.6); load and re-save it with torch.save in a recent torch");
  ZipReader zip(std::move(bytes), path);
  if (zip.entries().empty()) throw InputError(path, 0, "not a checkpoint: an empty ZIP archive");
  // Every entry lies in one folder named after the archive (torch's reader takes it from the first).
  const std::string& first = zip.entries().front().name;
  const size_t slash = first.find('/');
  if (slash == std::string::npos) throw InputError(path, 0, "not a checkpoint: entry " + foreign_text(first) + " is not in an archive folder");
  std::string prefix = first.substr(0, slash + 1);
  const ZipEntry* pkl = zip.find(prefix + "data.pkl");
  if (!pkl) throw InputError(path, 0, "not a checkpoint: no " + shown_name(prefix + "data.pkl") + " (is this a torch.save file?)");
  const ZipEntry* version = zip.find(prefix + "version");
  if (!version) version = zip.find(prefix + ".data/version");
  if (version) {
    const std::string v(zip.data(*version));
    if (v.empty() || v[0] < '1' || v[0] > '9' || (v.size() > 1 && v[1] != '\n' && v[1] != '\r'))
      throw InputError(path, 0, "not a checkpoint: archive format version " + foreign_text(v) + " is not one torch writes (1..9)");
  }
  if (const ZipEntry* order = zip.find(prefix + "byteorder"); order && zip.data(*order) != "little")
    throw InputError(path, 0, "checkpoint byte order " + foreign_text(zip.data(*order)) + " is not supported (little only)");
  PyRef root = read_pickle(zip.data(*pkl), path + " (" + shown_name(prefix + "data.pkl") + ")");
  return TorchFile(std::move(zip), std::move(prefix), std::move(root), static_cast<uint64_t>(size));
}

std::string_view TorchFile::storage_bytes(const PyTensor& t, const std::string& name) const {
  const ZipEntry* e = zip_.find(prefix_ + "data/" + t.key);
  if (!e) throw InputError(path(), 0, "tensor " + shown_name(name) + ": its storage " + shown_name(prefix_ + "data/" + t.key) + " is missing");
  return zip_.data(*e);
}

uint64_t TorchFile::check(const PyTensor& t, const std::string& name) const {
  const int esize = element_size(t.storage_type);
  if (t.storage_type != "FloatStorage" && t.storage_type != "HalfStorage" && t.storage_type != "BFloat16Storage")
    throw InputError(path(), 0, "tensor " + shown_name(name) + " has dtype " + shown_name(t.storage_type) +
                                    "; float32, float16 and bfloat16 are read");
  const std::string_view storage = storage_bytes(t, name);
  const uint64_t storage_numel = storage.size() / static_cast<uint64_t>(esize);
  if (static_cast<uint64_t>(t.storage_numel) > storage_numel)
    throw InputError(path(), 0, "tensor " + shown_name(name) + ": storage " + shown_name(t.key) + " declares " + std::to_string(t.storage_numel) +
                                    " elements but holds " + std::to_string(storage_numel));
  // Elements and the last one's index, checked in 64 bits.
  uint64_t numel = 1, last = static_cast<uint64_t>(t.offset);
  for (size_t k = 0; k < t.shape.size(); ++k) {
    const auto d = static_cast<uint64_t>(t.shape[k]), s = static_cast<uint64_t>(t.stride[k]);
    uint64_t span = 0;
    if (__builtin_mul_overflow(numel, d, &numel) || (d > 0 && __builtin_mul_overflow(d - 1, s, &span)) ||
        __builtin_add_overflow(last, span, &last))
      throw InputError(path(), 0, "tensor " + shown_name(name) + ": its size overflows");
  }
  if (numel > 0 && last >= static_cast<uint64_t>(t.storage_numel))
    throw InputError(path(), 0, "tensor " + shown_name(name) + " reaches element " + std::to_string(last) + " of a storage of " +
                                    std::to_string(t.storage_numel));
  // A view that repeats elements (a zero stride, as expand() makes) could claim far more
  // elements than its file holds: one float as [2^30] asked 4 GB. No parameter is such a view.
  if (numel > static_cast<uint64_t>(t.storage_numel))
    throw InputError(path(), 0, "tensor " + shown_name(name) + " has " + std::to_string(numel) +
                                    " elements, more than its storage's " + std::to_string(t.storage_numel) +
                                    " (a view that repeats elements)");
  return numel * static_cast<uint64_t>(esize);  // numel <= the storage's elements: no overflow
}

std::vector<float> TorchFile::floats(const PyTensor& t, const std::string& name) const {
  const int esize = element_size(t.storage_type);
  const uint64_t numel = check(t, name) / static_cast<uint64_t>(esize);
  const std::string_view storage = storage_bytes(t, name);
  std::vector<float> out(numel);
  std::vector<int64_t> index(t.shape.size(), 0);
  const char* base = storage.data();
  for (uint64_t n = 0; n < numel; ++n) {
    uint64_t at = static_cast<uint64_t>(t.offset);
    for (size_t k = 0; k < index.size(); ++k) at += static_cast<uint64_t>(index[k] * t.stride[k]);
    if (esize == 4) {
      out[n] = load_le<float>(base + at * 4);
    } else {
      const uint16_t h = load_le<uint16_t>(base + at * 2);
      out[n] = t.storage_type == "HalfStorage" ? half_to_float(h) : std::bit_cast<float>(static_cast<uint32_t>(h) << 16);
    }
    for (size_t k = index.size(); k-- > 0;) {  // next row-major index
      if (++index[k] < t.shape[k]) break;
      index[k] = 0;
    }
  }
  return out;
}

void write_torch_file(const std::string& path, const std::string& pickle,
                      const std::vector<std::pair<std::string, std::span<const float>>>& storages) {
  ZipWriter zip;
  zip.add("archive/data.pkl", pickle);
  zip.add("archive/byteorder", "little");
  for (const auto& [key, data] : storages)
    zip.add("archive/data/" + key, std::string_view(reinterpret_cast<const char*>(data.data()), data.size_bytes()));
  zip.add("archive/version", "3\n");
  // AtomicFile: a temporary of its own beside `path` (never a fixed name another writer
  // could share), fsync, rename, fsync of the folder; WriteError naming the path on failure.
  write_file_atomically(path, zip.finish());
}

}  // namespace mapfw::interop
