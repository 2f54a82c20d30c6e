#pragma once
// Map-name patterns of suite files (`pick: {name: ...}`, a folder's `pattern:`), compiled
// with std::regex only after a check that refuses what would make it backtrack for minutes.
#include <regex>
#include <string>

namespace mapfw::eval::detail {

// Throws mapfw::InputError naming `source` and `what` (e.g. "map name pattern") for a pattern
// that is refused or does not compile.
std::regex compile_name_pattern(const std::string& pattern, const std::string& source, const std::string& what);

}  // namespace mapfw::eval::detail
