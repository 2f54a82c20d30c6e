#pragma once
// Observations as text, for exchanging inputs with other tools (`mapfw model
// forward`, the parity tests): one observation per line, 256 token ids
// separated by spaces; blank lines are skipped.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace mapfw::interop {

// The longest line an observation reader takes: 256 ids are under 1 KB of text and a
// `mapfw tokens --json` line a few KB, so 1 MiB is generous; a line without end (a stream
// that never sends '\n') is refused at it instead of growing without bound.
inline constexpr size_t kMaxObservationLineBytes = size_t{1} << 20;

// All observations of the file, concatenated (n x 256 ids). A field is digits
// only; fields are separated by spaces or tabs (a line may end in \r). Throws
// mapfw::InputError naming the file, the line and, for a bad byte or token, the
// column (1-based byte): not 256 fields, a field that is not an id below
// `vocab`, any other byte (a NUL, a sign, trailing text), or an empty file.
std::vector<uint8_t> read_token_lines(const std::string& path, int vocab = 67);

// One line of such a file (line `number` of `path`, for the errors above; a trailing \r already
// removed): its 256 ids appended to `out`, true; false for a blank line, which adds nothing.
bool parse_token_line(const std::string& line, const std::string& path, int number, int vocab, std::vector<uint8_t>& out);

}  // namespace mapfw::interop
