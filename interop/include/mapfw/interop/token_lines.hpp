#pragma once
// Observations as text, for exchanging inputs with other tools (`mapfw model
// forward`, the parity tests): one observation per line, 256 token ids
// separated by spaces; blank lines are skipped.
#include <cstdint>
#include <string>
#include <vector>

namespace mapfw::interop {

// All observations of the file, concatenated (n x 256 ids). Throws
// mapfw::InputError naming the file and the line of a bad observation (not
// 256 fields, or a field that is not an id below `vocab`), or an empty file.
std::vector<uint8_t> read_token_lines(const std::string& path, int vocab = 67);

}  // namespace mapfw::interop
