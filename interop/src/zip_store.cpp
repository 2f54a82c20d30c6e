// STORED-only ZIP reading and writing (zip_store.hpp). Field offsets follow the
// ZIP application note (APPNOTE 6.3): local header 0x04034b50, central directory
// entry 0x02014b50, end of central directory 0x06054b50 and its ZIP64 forms.
#include "mapfw/interop/zip_store.hpp"

#include <algorithm>
#include <limits>

#include "mapfw/core/byte_io.hpp"
#include "mapfw/core/crc32.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/foreign_text.hpp"

namespace mapfw::interop {

namespace {

constexpr uint32_t kLocalSig = 0x04034b50, kCentralSig = 0x02014b50, kEndSig = 0x06054b50;
constexpr uint32_t kZip64EndSig = 0x06064b50, kZip64LocatorSig = 0x07064b50;
constexpr uint64_t kAlign = 64;

// Reads inside the archive, each checked (no pos + n that could wrap); `what` names the
// record for the error.
struct Cursor {
  ByteReader bytes;
  const std::string& source;
  bool fits(uint64_t pos, uint64_t n) const { return bytes.fits(pos, n); }
  template <class T>
  T get(uint64_t pos, const char* what) const {
    if (!fits(pos, sizeof(T))) throw InputError(source, 0, std::string("not a checkpoint: ZIP ") + what + " lies outside the file");
    return bytes.get_at<T>(pos);
  }
};

}  // namespace

ZipReader::ZipReader(std::string bytes, std::string source) : bytes_(std::move(bytes)), source_(std::move(source)) {
  const Cursor c{ByteReader(bytes_), source_};
  auto fail = [&](const std::string& what) { throw InputError(source_, 0, "not a checkpoint: " + what); };
  if (bytes_.size() < 22) fail("too short for a ZIP archive (" + std::to_string(bytes_.size()) + " bytes)");
  // The end record sits in the last 22 + 65535 (comment) bytes.
  uint64_t end = std::numeric_limits<uint64_t>::max();
  const uint64_t lowest = bytes_.size() > 22 + 65535 ? bytes_.size() - 22 - 65535 : 0;
  for (uint64_t p = bytes_.size() - 22 + 1; p-- > lowest;)
    if (c.get<uint32_t>(p, "end record") == kEndSig) {
      end = p;
      break;
    }
  if (end == std::numeric_limits<uint64_t>::max()) fail("no ZIP end-of-central-directory record (torch.save writes a ZIP archive)");
  uint64_t count = c.get<uint16_t>(end + 10, "end record");
  uint64_t cd_size = c.get<uint32_t>(end + 12, "end record");
  uint64_t cd_offset = c.get<uint32_t>(end + 16, "end record");
  if (end >= 20 && c.get<uint32_t>(end - 20, "ZIP64 locator") == kZip64LocatorSig) {
    const uint64_t z = c.get<uint64_t>(end - 20 + 8, "ZIP64 locator");
    if (c.get<uint32_t>(z, "ZIP64 end record") != kZip64EndSig) fail("bad ZIP64 end record");
    count = c.get<uint64_t>(z + 32, "ZIP64 end record");
    cd_size = c.get<uint64_t>(z + 40, "ZIP64 end record");
    cd_offset = c.get<uint64_t>(z + 48, "ZIP64 end record");
  }
  if (!c.fits(cd_offset, cd_size)) fail("the central directory lies outside the file");
  if (count > cd_size / 46) fail("the central directory claims " + std::to_string(count) + " entries in " + std::to_string(cd_size) + " bytes");
  entries_.reserve(count);
  std::vector<uint32_t> crcs;
  crcs.reserve(count);
  uint64_t p = cd_offset;
  for (uint64_t i = 0; i < count; ++i) {
    if (c.get<uint32_t>(p, "central directory") != kCentralSig) fail("bad central directory entry " + std::to_string(i));
    const uint16_t method = c.get<uint16_t>(p + 10, "central directory");
    const uint32_t crc = c.get<uint32_t>(p + 16, "central directory");
    uint64_t csize = c.get<uint32_t>(p + 20, "central directory");
    uint64_t usize = c.get<uint32_t>(p + 24, "central directory");
    const uint16_t name_len = c.get<uint16_t>(p + 28, "central directory");
    const uint16_t extra_len = c.get<uint16_t>(p + 30, "central directory");
    const uint16_t comment_len = c.get<uint16_t>(p + 32, "central directory");
    uint64_t header = c.get<uint32_t>(p + 42, "central directory");
    if (!c.fits(p + 46, uint64_t{name_len} + extra_len + comment_len)) fail("central directory entry " + std::to_string(i) + " is truncated");
    ZipEntry e;
    e.name.assign(bytes_.data() + p + 46, name_len);
    const std::string shown = shown_name(e.name);
    // ZIP64 extra field (id 1): the 64-bit values of the fields set to 0xffffffff, in order.
    for (uint64_t x = p + 46 + name_len, xe = x + extra_len; x + 4 <= xe;) {
      const uint16_t id = c.get<uint16_t>(x, "extra field"), n = c.get<uint16_t>(x + 2, "extra field");
      if (n > xe - x - 4) fail("entry " + shown + ": bad extra field");
      if (id == 1) {
        uint64_t q = x + 4;
        auto next = [&](uint64_t& field) {
          if (field != 0xffffffffu) return;
          if (q + 8 > x + 4 + n) fail("entry " + shown + ": short ZIP64 field");
          field = c.get<uint64_t>(q, "ZIP64 field");
          q += 8;
        };
        next(usize);
        next(csize);
        next(header);
      }
      x += 4 + n;
    }
    if (method != 0)
      fail("entry " + shown + " is compressed (method " + std::to_string(method) +
           "); torch.save stores entries uncompressed, and only such archives are read");
    if (csize != usize) fail("entry " + shown + ": stored size " + std::to_string(csize) + " != size " + std::to_string(usize));
    if (c.get<uint32_t>(header, "local header") != kLocalSig) fail("entry " + shown + ": bad local header");
    const uint64_t data = header + 30 + c.get<uint16_t>(header + 26, "local header") + c.get<uint16_t>(header + 28, "local header");
    if (!c.fits(data, usize)) fail("entry " + shown + " (" + std::to_string(usize) + " bytes) lies outside the file");
    e.data_offset = data;
    e.size = usize;
    entries_.push_back(std::move(e));
    crcs.push_back(crc);
    p += 46 + uint64_t{name_len} + extra_len + comment_len;
  }
  // Entries whose data overlap are refused before any CRC is computed: a directory that
  // points many entries at one payload would otherwise cost its size once per entry (a
  // 1 MB file, seconds of CRC work). Disjoint data bound the CRC work by the file's size.
  std::vector<size_t> order;  // entries with data (an empty one shares nothing)
  for (size_t i = 0; i < entries_.size(); ++i)
    if (entries_[i].size > 0) order.push_back(i);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return entries_[a].data_offset != entries_[b].data_offset ? entries_[a].data_offset < entries_[b].data_offset
                                                             : entries_[a].size < entries_[b].size;
  });
  for (size_t k = 1; k < order.size(); ++k) {
    const ZipEntry &before = entries_[order[k - 1]], &after = entries_[order[k]];
    if (after.data_offset < before.data_offset + before.size)
      fail("entries " + shown_name(before.name) + " and " + shown_name(after.name) +
           " share bytes " + std::to_string(after.data_offset) + ".. of the file (a ZIP entry's data is its own)");
  }
  for (size_t i = 0; i < entries_.size(); ++i)
    if (crc32(data(entries_[i])) != crcs[i])
      fail("entry " + shown_name(entries_[i].name) + ": CRC-32 mismatch (the file is corrupt)");
  // Names in order, for lookups in log time (a checkpoint looks one up per tensor); a name
  // given twice would make which entry is read a matter of search order, so it is refused.
  by_name_.resize(entries_.size());
  for (size_t i = 0; i < by_name_.size(); ++i) by_name_[i] = i;
  std::sort(by_name_.begin(), by_name_.end(), [&](size_t a, size_t b) { return entries_[a].name < entries_[b].name; });
  for (size_t k = 1; k < by_name_.size(); ++k)
    if (entries_[by_name_[k - 1]].name == entries_[by_name_[k]].name)
      fail("entry " + shown_name(entries_[by_name_[k]].name) + " appears twice in the central directory");
}

const ZipEntry* ZipReader::find(std::string_view name) const {
  const auto it = std::lower_bound(by_name_.begin(), by_name_.end(), name,
                                   [&](size_t i, std::string_view n) { return entries_[i].name < n; });
  return it != by_name_.end() && entries_[*it].name == name ? &entries_[*it] : nullptr;
}

void ZipWriter::add(const std::string& name, std::string_view data) {
  if (data.size() >= 0xffffffffu || out_.size() >= 0xffffffffu)
    throw std::length_error("checkpoint export: archives of 4 GiB or more are not written (entry " + name + ")");
  ByteWriter w(out_);
  const uint64_t header = out_.size();
  const uint32_t crc = crc32(data);
  // Pad the extra field so that the data starts on a 64-byte boundary.
  uint64_t pad = (kAlign - (header + 30 + name.size() + 4) % kAlign) % kAlign;
  w.put<uint32_t>(kLocalSig);
  w.put<uint16_t>(20);  // version needed
  w.put<uint16_t>(0);   // flags
  w.put<uint16_t>(0);   // STORED
  w.put<uint16_t>(0);   // time
  w.put<uint16_t>(0x21);  // date: 1980-01-01
  w.put<uint32_t>(crc);
  w.put<uint32_t>(static_cast<uint32_t>(data.size()));
  w.put<uint32_t>(static_cast<uint32_t>(data.size()));
  w.put<uint16_t>(static_cast<uint16_t>(name.size()));
  w.put<uint16_t>(static_cast<uint16_t>(4 + pad));
  out_ += name;
  w.put<uint16_t>(0x4246);  // "FB": padding, the id torch's writer uses
  w.put<uint16_t>(static_cast<uint16_t>(pad));
  out_.append(pad, 'Z');
  out_.append(data);
  central_.push_back({name, crc, data.size(), header});
}

std::string ZipWriter::finish() {
  ByteWriter w(out_);
  const uint64_t cd_offset = out_.size();
  for (const Central& e : central_) {
    w.put<uint32_t>(kCentralSig);
    w.put<uint16_t>(20);  // made by
    w.put<uint16_t>(20);  // needed
    w.put<uint16_t>(0);
    w.put<uint16_t>(0);
    w.put<uint16_t>(0);
    w.put<uint16_t>(0x21);
    w.put<uint32_t>(e.crc);
    w.put<uint32_t>(static_cast<uint32_t>(e.size));
    w.put<uint32_t>(static_cast<uint32_t>(e.size));
    w.put<uint16_t>(static_cast<uint16_t>(e.name.size()));
    w.put<uint16_t>(0);  // extra
    w.put<uint16_t>(0);  // comment
    w.put<uint16_t>(0);  // disk
    w.put<uint16_t>(0);  // internal attributes
    w.put<uint32_t>(0);  // external attributes
    w.put<uint32_t>(static_cast<uint32_t>(e.header_offset));
    out_ += e.name;
  }
  const uint64_t cd_size = out_.size() - cd_offset;
  if (out_.size() >= 0xffffffffu || central_.size() >= 0xffff)
    throw std::length_error("checkpoint export: archive too large for a plain ZIP end record");
  w.put<uint32_t>(kEndSig);
  w.put<uint16_t>(0);
  w.put<uint16_t>(0);
  w.put<uint16_t>(static_cast<uint16_t>(central_.size()));
  w.put<uint16_t>(static_cast<uint16_t>(central_.size()));
  w.put<uint32_t>(static_cast<uint32_t>(cd_size));
  w.put<uint32_t>(static_cast<uint32_t>(cd_offset));
  w.put<uint16_t>(0);
  central_.clear();
  return std::move(out_);
}

}  // namespace mapfw::interop
