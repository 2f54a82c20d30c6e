#pragma once
// The observations `mapfw model forward --tokens` reads: a file, or standard input for "-". Each
// line is either a token line (interop/token_lines.hpp: 256 ids separated by spaces) or a JSON
// object as `mapfw tokens --json` writes it, whose "tokens" member is the 256 ids (its other
// members, such as "agents", are not read), so that the one command's output is the other's input.
#include <cstdint>
#include <string>
#include <vector>

namespace mapfw::app {

// All observations, concatenated (n x 256 ids). Throws mapfw::InputError naming the file ("stdin"
// for "-"), the line and, in a JSON line, the member or element: not JSON, no "tokens" array,
// not 256 of them, an element that is not an id below `vocab`; and for no observation at all.
std::vector<uint8_t> read_observations(const std::string& path, int vocab);

}  // namespace mapfw::app
