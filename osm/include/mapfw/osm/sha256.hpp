#pragma once
// SHA-256 (OpenSSL's EVP interface), hex digests: the project's one implementation.
// It lives here because osm is the lowest layer that needs it (provenance.json names the
// extract a dataset was cut from by its SHA-256); the layers above reuse it: eval names a
// MAPF-World model by the SHA-256 of its weight file (docs/weights.md, "Model identity"),
// the service addresses uploaded models and shard files by it. core, solvers, tokens and
// model must build with nothing but a C++20 compiler and Eigen, so they hash nothing.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

struct evp_md_ctx_st;  // OpenSSL's EVP_MD_CTX, kept out of this header

namespace mapfw::osm {

// Incremental SHA-256: update() with the bytes in order, then hex() once.
class Sha256 {
 public:
  Sha256();
  void update(std::string_view bytes);
  std::string hex();  // 64 lowercase hex digits; finishes the hash

 private:
  std::unique_ptr<evp_md_ctx_st, void (*)(evp_md_ctx_st*)> ctx_;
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

}  // namespace mapfw::osm
