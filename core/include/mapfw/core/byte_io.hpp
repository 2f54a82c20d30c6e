#pragma once
// Little-endian bytes, for every binary format of the project: shard files
// (docs/shards.md), weight files, ZIP archives and pickles of torch checkpoints,
// Arrow IPC files and their flatbuffers. As SQLite's sqlite3Get4byte/Put4byte
// serve every page format, one way to get and put a scalar serves every file
// format here: the bytes on disk are the same whatever the host's byte order, and
// a format's code says only which field goes where. A little-endian host loads
// and stores with one memcpy (what the compiler makes of the byte loop anyway).
//
// ByteReader is the one bounds-checked cursor: every read is checked against the
// bytes' end without a sum that could wrap (offsets and lengths come from files),
// and a read that would leave them calls the format's `overrun`, which throws the
// format's own error (naming its file and part). CRC-32 is in crc32.hpp.
#include <bit>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string_view>
#include <type_traits>

namespace mapfw {

// What the helpers read and write: integers and IEEE floats of 1 to 8 bytes.
template <class T>
concept LeScalar = (std::is_integral_v<T> || std::is_floating_point_v<T>) && sizeof(T) <= 8 && !std::is_same_v<T, bool>;

namespace byte_io_detail {
template <size_t N> struct Unsigned;
template <> struct Unsigned<1> { using type = uint8_t; };
template <> struct Unsigned<2> { using type = uint16_t; };
template <> struct Unsigned<4> { using type = uint32_t; };
template <> struct Unsigned<8> { using type = uint64_t; };
}  // namespace byte_io_detail

// The T stored little-endian at p (no alignment needed).
template <LeScalar T>
T load_le(const void* p) {
  using U = typename byte_io_detail::Unsigned<sizeof(T)>::type;
  U u;
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(&u, p, sizeof u);
  } else {
    const auto* b = static_cast<const unsigned char*>(p);
    u = 0;
    for (size_t k = 0; k < sizeof u; ++k) u = static_cast<U>(u | static_cast<U>(b[k]) << (8 * k));
  }
  return std::bit_cast<T>(u);
}

// Stores v little-endian at p.
template <LeScalar T>
void store_le(void* p, T v) {
  using U = typename byte_io_detail::Unsigned<sizeof(T)>::type;
  const U u = std::bit_cast<U>(v);
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(p, &u, sizeof u);
  } else {
    auto* b = static_cast<unsigned char*>(p);
    for (size_t k = 0; k < sizeof u; ++k) b[k] = static_cast<unsigned char>(u >> (8 * k));
  }
}

// An unsigned value of `n` bytes (0..8), for formats whose field widths are data
// (a flatbuffer's scalars, a shard's column widths).
inline uint64_t load_le_n(const void* p, size_t n) {
  const auto* b = static_cast<const unsigned char*>(p);
  uint64_t v = 0;
  for (size_t k = 0; k < n && k < 8; ++k) v |= static_cast<uint64_t>(b[k]) << (8 * k);
  return v;
}
inline void store_le_n(void* p, uint64_t v, size_t n) {
  auto* b = static_cast<unsigned char*>(p);
  for (size_t k = 0; k < n && k < 8; ++k) b[k] = static_cast<unsigned char>(v >> (8 * k));
}

// Appends little-endian scalars and raw bytes to a contiguous byte container the
// caller owns (std::string, std::vector<char> or std::vector<uint8_t>).
template <class Bytes>
class ByteWriter {
 public:
  explicit ByteWriter(Bytes& out) : out_(out) {}
  template <LeScalar T>
  void put(T v) {
    unsigned char b[sizeof(T)];
    store_le(b, v);
    // Byte by byte: GCC 12 at -O3 warns falsely (stringop-overflow) on a small insert into a new vector.
    for (const unsigned char c : b) out_.push_back(static_cast<typename Bytes::value_type>(c));
  }
  void put_n(uint64_t v, size_t n) {  // n <= 8
    unsigned char b[8];
    store_le_n(b, v, n);
    for (size_t k = 0; k < n && k < 8; ++k) out_.push_back(static_cast<typename Bytes::value_type>(b[k]));
  }
  void bytes(const void* p, size_t n) {
    const auto* b = static_cast<const typename Bytes::value_type*>(p);
    out_.insert(out_.end(), b, b + n);
  }
  void bytes(std::string_view s) { bytes(s.data(), s.size()); }
  // Overwrites a scalar written earlier (a size known only at the end); `at` + sizeof(T) <= size().
  template <LeScalar T>
  void patch(size_t at, T v) {
    store_le(out_.data() + at, v);
  }
  size_t size() const { return out_.size(); }

 private:
  Bytes& out_;
};

// Reads inside [0, size()). Sequential reads (get, bytes, skip) move pos(); the _at
// forms read anywhere and move nothing.
class ByteReader {
 public:
  // Called with the offset and length of a read that does not fit; must throw the
  // format's error. Without one, std::out_of_range is thrown.
  using Overrun = std::function<void(uint64_t at, uint64_t n)>;

  ByteReader(const void* data, size_t size, Overrun overrun = {})
      : data_(static_cast<const unsigned char*>(data)), size_(size), overrun_(std::move(overrun)) {}
  explicit ByteReader(std::string_view bytes, Overrun overrun = {})
      : ByteReader(bytes.data(), bytes.size(), std::move(overrun)) {}

  // Whether [at, at + n) lies inside the bytes (no sum that could wrap).
  bool fits(uint64_t at, uint64_t n) const { return at <= size_ && n <= size_ - at; }
  size_t size() const { return size_; }
  uint64_t pos() const { return pos_; }
  uint64_t remaining() const { return pos_ < size_ ? size_ - pos_ : 0; }
  const unsigned char* data() const { return data_; }

  template <LeScalar T>
  T get_at(uint64_t at) const {
    need(at, sizeof(T));
    return load_le<T>(data_ + at);
  }
  uint64_t get_n_at(uint64_t at, size_t n) const {
    need(at, n);
    return load_le_n(data_ + at, n);
  }
  std::string_view bytes_at(uint64_t at, uint64_t n) const {
    need(at, n);
    return {reinterpret_cast<const char*>(data_ + at), static_cast<size_t>(n)};
  }

  template <LeScalar T>
  T get() {
    const T v = get_at<T>(pos_);
    pos_ += sizeof(T);
    return v;
  }
  std::string_view bytes(uint64_t n) {
    const std::string_view v = bytes_at(pos_, n);
    pos_ += n;
    return v;
  }
  void skip(uint64_t n) {
    need(pos_, n);
    pos_ += n;
  }
  void seek(uint64_t at) {
    need(at, 0);
    pos_ = at;
  }
  // Reads from here on stay inside the first n bytes (n <= size()), e.g. a header
  // whose size a field declared. pos() stays, even past the new end (then every read fails).
  void narrow(size_t n) {
    if (n < size_) size_ = n;
  }

 private:
  void need(uint64_t at, uint64_t n) const {
    if (!fits(at, n)) overrun(at, n);
  }
  [[noreturn]] void overrun(uint64_t at, uint64_t n) const;

  const unsigned char* data_;
  size_t size_;
  uint64_t pos_ = 0;
  Overrun overrun_;
};

}  // namespace mapfw
