#pragma once
// Plain-text tables for terminals: every column as wide as its widest cell
// (counted in characters, so "±" is one), two spaces between columns, no
// trailing spaces. `align` holds 'l' or 'r' per column (names left, numbers
// right); columns past its end are right-aligned. Row 0 is the header; a row
// may have fewer or more cells than it.
#include <cstddef>
#include <string>
#include <vector>

namespace mapfw::eval {

std::string format_text_table(const std::vector<std::vector<std::string>>& rows, const std::string& align);

// Characters (UTF-8 code points) in `s`.
size_t display_width(const std::string& s);

}  // namespace mapfw::eval
