// Hand-written FlatBuffers writer and checked reader; see flatbuffer.hpp.
#include "mapfw/arrow/flatbuffer.hpp"

#include <algorithm>

#include "mapfw/core/byte_io.hpp"
#include "mapfw/core/errors.hpp"

namespace mapfw::arrow::fb {

// ---- writing -----------------------------------------------------------------

void Builder::align(size_t a) {
  while (buf_.size() % a != 0) buf_.push_back(0);
}

void Builder::put(uint64_t bits, size_t size) { ByteWriter(buf_).put_n(bits, size); }

void Builder::patch_u32(size_t at, uint32_t v) { store_le(buf_.data() + at, v); }

uint32_t Builder::table(const std::vector<Field>& fields) {
  uint16_t slots = 0;
  for (const auto& f : fields) slots = std::max<uint16_t>(slots, f.slot + 1);
  // vtable first (before the table: the table's i32 points back to it).
  align(2);
  const size_t vtable = buf_.size();
  put(4 + 2 * slots, 2);
  put(0, 2);  // table size, patched below
  for (uint16_t s = 0; s < slots; ++s) put(0, 2);
  // The table starts 4 bytes before an 8-byte boundary, so that its fields,
  // largest first, are aligned to their size.
  while (buf_.size() % 8 != 4) buf_.push_back(0);
  const size_t start = buf_.size();
  put(static_cast<uint32_t>(start - vtable), 4);
  std::vector<const Field*> order;
  for (const auto& f : fields) order.push_back(&f);
  std::stable_sort(order.begin(), order.end(), [](const Field* a, const Field* b) { return a->size > b->size; });
  std::vector<std::pair<size_t, const Field*>> children;
  for (const Field* f : order) {
    align(f->size);
    const size_t at = buf_.size();
    put(f->bits, f->size);
    const size_t entry = vtable + 4 + 2 * f->slot;
    buf_[entry] = static_cast<uint8_t>(at - start);
    buf_[entry + 1] = static_cast<uint8_t>((at - start) >> 8);
    if (f->child) children.emplace_back(at, f);
  }
  const size_t size = buf_.size() - start;
  buf_[vtable + 2] = static_cast<uint8_t>(size);
  buf_[vtable + 3] = static_cast<uint8_t>(size >> 8);
  for (const auto& [at, f] : children) {
    const uint32_t target = f->child(*this);
    patch_u32(at, static_cast<uint32_t>(target - at));
  }
  return static_cast<uint32_t>(start);
}

uint32_t Builder::string(std::string_view s) {
  align(4);
  const size_t at = buf_.size();
  put(s.size(), 4);
  buf_.insert(buf_.end(), s.begin(), s.end());
  buf_.push_back(0);  // FlatBuffers strings are also zero-terminated
  return static_cast<uint32_t>(at);
}

uint32_t Builder::tables(const std::vector<Writer>& items) {
  align(4);
  const size_t at = buf_.size();
  put(items.size(), 4);
  const size_t first = buf_.size();
  for (size_t i = 0; i < items.size(); ++i) put(0, 4);
  for (size_t i = 0; i < items.size(); ++i) {
    const uint32_t target = items[i](*this);
    const size_t slot = first + 4 * i;
    patch_u32(slot, static_cast<uint32_t>(target - slot));
  }
  return static_cast<uint32_t>(at);
}

uint32_t Builder::structs(const uint8_t* data, size_t elem_size, size_t count, size_t align_to) {
  // The elements (after the u32 count) must be aligned to the struct's alignment.
  align(4);
  while ((buf_.size() + 4) % align_to != 0) buf_.push_back(0);
  const size_t at = buf_.size();
  put(count, 4);
  buf_.insert(buf_.end(), data, data + elem_size * count);
  return static_cast<uint32_t>(at);
}

std::vector<uint8_t> Builder::finish(const Writer& root) {
  Builder b;
  b.put(0, 4);
  const uint32_t at = root(b);
  b.patch_u32(0, at);
  b.align(8);
  return std::move(b.buf_);
}

// ---- reading -----------------------------------------------------------------

void Buffer::fail(const std::string& message) const { throw InputError(source, 0, what + ": " + message); }

void Buffer::require(size_t at, size_t size) const {
  if (at > bytes.size() || size > bytes.size() - at) {
    fail("metadata offset " + std::to_string(at) + " lies outside its " + std::to_string(bytes.size()) +
         "-byte flatbuffer (corrupt file)");
  }
}

uint64_t Buffer::read(size_t at, size_t size) const {
  require(at, size);
  if (size > sizeof(uint64_t)) fail("internal: a scalar of " + std::to_string(size) + " bytes");
  return load_le_n(bytes.data() + at, size);
}

Table::Table(const Buffer* b, size_t pos) : b_(b), pos_(pos) {
  const auto back = static_cast<int32_t>(b->read(pos, 4));
  const int64_t vt = static_cast<int64_t>(pos) - back;
  if (vt < 0 || static_cast<uint64_t>(vt) + 4 > b->bytes.size()) b->fail("table with a vtable outside the buffer");
  vtable_ = static_cast<size_t>(vt);
  vtable_size_ = static_cast<uint16_t>(b->read(vtable_, 2));
  const auto table_size = static_cast<uint16_t>(b->read(vtable_ + 2, 2));
  if (vtable_size_ < 4 || vtable_size_ % 2 != 0) b->fail("malformed vtable");
  b->require(vtable_, vtable_size_);    // the whole vtable is inside
  if (table_size > 0) b->require(pos_, table_size);  // the whole table is inside
}

Table Table::root(const Buffer& b) { return Table(&b, static_cast<size_t>(b.read(0, 4))); }

size_t Table::field_pos(uint16_t slot) const {
  const size_t entry = 4 + 2 * static_cast<size_t>(slot);
  if (entry + 2 > vtable_size_) return 0;  // a field newer than this vtable: absent
  const auto off = static_cast<uint16_t>(b_->read(vtable_ + entry, 2));
  return off == 0 ? 0 : pos_ + off;
}

uint64_t Table::scalar(uint16_t slot, size_t size, uint64_t fallback) const {
  const size_t at = field_pos(slot);
  return at == 0 ? fallback : b_->read(at, size);
}

size_t Table::target(uint16_t slot) const {
  const size_t at = field_pos(slot);
  if (at == 0) return 0;
  const uint64_t off = b_->read(at, 4);
  if (off == 0) b_->fail("zero offset");
  return at + static_cast<size_t>(off);
}

std::optional<Table> Table::table(uint16_t slot) const {
  const size_t t = target(slot);
  if (t == 0) return std::nullopt;
  return Table(b_, t);
}

std::optional<std::string> Table::string(uint16_t slot) const {
  const size_t t = target(slot);
  if (t == 0) return std::nullopt;
  const auto n = static_cast<size_t>(b_->read(t, 4));
  b_->require(t + 4, n);
  return std::string(reinterpret_cast<const char*>(b_->bytes.data() + t + 4), n);
}

Vector Table::vector(uint16_t slot) const {
  const size_t t = target(slot);
  if (t == 0) return {};
  return Vector(b_, t + 4, static_cast<uint32_t>(b_->read(t, 4)));
}

Table Vector::table(uint32_t i) const {
  if (i >= count_) b_->fail("vector index out of range");
  const size_t slot = start_ + 4 * static_cast<size_t>(i);
  return Table(b_, slot + static_cast<size_t>(b_->read(slot, 4)));
}

size_t Vector::struct_at(uint32_t i, size_t elem_size) const {
  if (i >= count_) b_->fail("vector index out of range");
  const size_t at = start_ + elem_size * i;
  b_->require(at, elem_size);
  return at;
}

}  // namespace mapfw::arrow::fb
