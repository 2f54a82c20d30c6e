#pragma once
// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, as zlib's crc32): the one
// checksum of the binary formats that carry one (a shard's parts, a ZIP entry).
#include <cstdint>
#include <span>
#include <string_view>

namespace mapfw {

// Continues a running CRC: crc32(b, crc32(a)) == crc32(a followed by b). Start with 0.
// (A span and a string_view, never a pointer and a size: crc32(p, n) and crc32(text, crc)
// would read alike.)
uint32_t crc32(std::span<const uint8_t> bytes, uint32_t crc = 0);
inline uint32_t crc32(std::string_view bytes, uint32_t crc = 0) {
  return crc32(std::span(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()), crc);
}

}  // namespace mapfw
