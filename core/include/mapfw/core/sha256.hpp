#pragma once
// SHA-256 (FIPS 180-4), hex digests: the project's one implementation. It lives in core,
// the bottom layer, because every layer above names bytes by it: osm's provenance.json names
// the extract a dataset was cut from, eval names a MAPF-World model by the SHA-256 of its
// weight file (docs/weights.md, "Model identity"), the service addresses uploaded models and
// shard files by it. core builds with nothing but a C++20 compiler, so this is plain C++.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace mapfw {

// Incremental SHA-256: update() with the bytes in order, then hex() once.
class Sha256 {
 public:
  Sha256();
  void update(std::string_view bytes);
  std::string hex();  // 64 lowercase hex digits; finishes the hash

 private:
  void compress(const unsigned char* block);  // one 64-byte block into state_

  std::array<uint32_t, 8> state_;
  std::array<unsigned char, 64> pending_{};  // bytes not yet making a whole block
  size_t pending_size_ = 0;
  uint64_t total_bytes_ = 0;
};

std::string sha256_hex(std::string_view bytes);

struct FileDigest {
  std::string sha256_hex;
  uint64_t bytes = 0;  // how many bytes were hashed
};
// Throws InputError naming the path when it cannot be read.
FileDigest sha256_file(const std::string& path);

// True for what Sha256::hex() writes: exactly 64 lowercase hex digits.
bool is_sha256_hex(std::string_view text);

}  // namespace mapfw
