#pragma once
// SHA-256 of a file (OpenSSL), recorded in provenance.json so a run can be tied
// to the exact extract it read.
#include <cstdint>
#include <string>

namespace mapfw::osm {

struct FileDigest {
  std::string sha256_hex;
  uint64_t bytes = 0;
};
// Throws InputError naming the path when it cannot be read.
FileDigest sha256_file(const std::string& path);

}  // namespace mapfw::osm
