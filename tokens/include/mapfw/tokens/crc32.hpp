#pragma once
// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, as zlib's crc32) for
// the per-block checksums of shard files.
#include <cstddef>
#include <cstdint>

namespace mapfw::tokens {

// Continues a running CRC: crc32(b, crc32(a)) == crc32(a followed by b). Start with 0.
uint32_t crc32(const void* data, size_t size, uint32_t crc = 0);

}  // namespace mapfw::tokens
