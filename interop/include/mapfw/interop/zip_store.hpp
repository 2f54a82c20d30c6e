#pragma once
// ZIP archives whose entries are STORED (not compressed): what torch.save writes
// (docs/interop.md). The reader checks every offset and size against the
// archive's length (64-bit, without sums that could wrap) and every entry's
// CRC-32, and refuses entries whose data overlap (so the CRC work is bounded by
// the archive's size) and names given twice; the writer aligns each entry's data
// to 64 bytes as torch does.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace mapfw::interop {

struct ZipEntry {
  std::string name;
  uint64_t data_offset = 0;  // where the entry's bytes start in the archive
  uint64_t size = 0;
};

class ZipReader {
 public:
  // Parses the central directory of `bytes`; throws mapfw::InputError naming
  // `source` when the bytes are not a ZIP archive, an entry is compressed, or
  // an offset, size or CRC-32 is wrong, two entries' data overlap or a name repeats.
  ZipReader(std::string bytes, std::string source);

  const std::vector<ZipEntry>& entries() const { return entries_; }
  const ZipEntry* find(std::string_view name) const;
  std::string_view data(const ZipEntry& e) const { return std::string_view(bytes_).substr(e.data_offset, e.size); }
  const std::string& source() const { return source_; }

 private:
  std::string bytes_;
  std::string source_;
  std::vector<ZipEntry> entries_;
  std::vector<size_t> by_name_;  // entries_ indices in name order
};

// Builds an archive in memory; entries STORED, data 64-byte aligned.
class ZipWriter {
 public:
  void add(const std::string& name, std::string_view data);
  std::string finish();

 private:
  struct Central {
    std::string name;
    uint32_t crc;
    uint64_t size, header_offset;
  };
  std::string out_;
  std::vector<Central> central_;
};

}  // namespace mapfw::interop
