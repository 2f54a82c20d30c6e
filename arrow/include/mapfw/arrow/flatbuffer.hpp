#pragma once
// The part of the FlatBuffers binary format that Arrow's IPC metadata uses
// (tables with scalar, offset and union fields; strings; vectors of tables and
// of structs), written and read by hand so that this layer needs nothing but
// C++20: the trainer reads Arrow datasets on machines without a package
// registry (docs/interop.md, "Arrow datasets", says why not Debian's flatbuffers).
//
// Format facts used here: a buffer starts with a u32 offset to the root table;
// a table starts with an i32 whose value is the distance back to its vtable;
// the vtable is u16 vtable size, u16 table size, then one u16 per field slot
// (the field's offset inside the table, 0 = absent); offsets to strings,
// vectors and tables are u32, relative to where they are stored, and point
// forward; a vector is a u32 count followed by its elements; all little-endian,
// every scalar aligned to its size.
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace mapfw::arrow::fb {

// ---- writing -----------------------------------------------------------------

// Lays objects out front to back; a table's children follow it, so every
// offset points forward as the format requires.
class Builder {
 public:
  // Writes one object (table, string or vector) and returns its position.
  using Writer = std::function<uint32_t(Builder&)>;
  struct Field {
    uint16_t slot;
    uint8_t size;   // bytes of the inline value (1, 2, 4, 8); 4 for an offset
    uint64_t bits;  // the scalar's value (two's complement); unused for an offset
    Writer child;   // set: an offset field to the object this writes
  };
  static Field u8(uint16_t slot, uint8_t v) { return {slot, 1, v, {}}; }
  static Field i16(uint16_t slot, int16_t v) { return {slot, 2, static_cast<uint16_t>(v), {}}; }
  static Field i32(uint16_t slot, int32_t v) { return {slot, 4, static_cast<uint32_t>(v), {}}; }
  static Field i64(uint16_t slot, int64_t v) { return {slot, 8, static_cast<uint64_t>(v), {}}; }
  static Field offset(uint16_t slot, Writer child) { return {slot, 4, 0, std::move(child)}; }

  uint32_t table(const std::vector<Field>& fields);
  uint32_t string(std::string_view s);
  uint32_t tables(const std::vector<Writer>& items);
  // A vector of `count` structs of `elem_size` bytes each (already little-endian).
  uint32_t structs(const uint8_t* data, size_t elem_size, size_t count, size_t align);

  // The whole buffer with `root` as its root table, padded to a multiple of 8 bytes.
  static std::vector<uint8_t> finish(const Writer& root);

 private:
  void align(size_t a);
  void put(uint64_t bits, size_t size);
  void patch_u32(size_t at, uint32_t v);
  std::vector<uint8_t> buf_;
};

// ---- reading -----------------------------------------------------------------

// Every access is bounds-checked; a violation throws mapfw::InputError naming
// `source` and `what` (e.g. the file and "footer").
class Table;
struct Buffer {
  std::span<const uint8_t> bytes;
  std::string source, what;
  [[noreturn]] void fail(const std::string& message) const;
  void require(size_t at, size_t size) const;    // [at, at + size) lies inside, or fail()
  uint64_t read(size_t at, size_t size) const;  // a little-endian scalar of at most 8 bytes, checked
};

class Vector {
 public:
  Vector() = default;
  Vector(const Buffer* b, size_t start, uint32_t count) : b_(b), start_(start), count_(count) {}
  uint32_t size() const { return count_; }
  Table table(uint32_t i) const;
  // The i-th struct of `elem_size` bytes: its position in the buffer.
  size_t struct_at(uint32_t i, size_t elem_size) const;
  const Buffer& buffer() const { return *b_; }

 private:
  const Buffer* b_ = nullptr;
  size_t start_ = 0;
  uint32_t count_ = 0;
};

class Table {
 public:
  Table(const Buffer* b, size_t pos);
  static Table root(const Buffer& b);

  bool has(uint16_t slot) const { return field_pos(slot) != 0; }
  uint64_t scalar(uint16_t slot, size_t size, uint64_t fallback) const;
  uint8_t u8(uint16_t slot, uint8_t fallback = 0) const { return static_cast<uint8_t>(scalar(slot, 1, fallback)); }
  int16_t i16(uint16_t slot, int16_t fallback = 0) const {
    return static_cast<int16_t>(scalar(slot, 2, static_cast<uint16_t>(fallback)));
  }
  int32_t i32(uint16_t slot, int32_t fallback = 0) const {
    return static_cast<int32_t>(scalar(slot, 4, static_cast<uint32_t>(fallback)));
  }
  int64_t i64(uint16_t slot, int64_t fallback = 0) const {
    return static_cast<int64_t>(scalar(slot, 8, static_cast<uint64_t>(fallback)));
  }
  std::optional<Table> table(uint16_t slot) const;
  std::optional<std::string> string(uint16_t slot) const;
  Vector vector(uint16_t slot) const;  // empty when absent
  const Buffer& buffer() const { return *b_; }

 private:
  size_t field_pos(uint16_t slot) const;  // absolute position, 0 if absent
  size_t target(uint16_t slot) const;     // where the offset stored in `slot` points, 0 if absent
  const Buffer* b_;
  size_t pos_, vtable_;
  uint16_t vtable_size_;
};

}  // namespace mapfw::arrow::fb
