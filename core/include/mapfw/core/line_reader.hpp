#pragma once
// One line of a text input with a cap on its length, for readers that may be fed a
// stream (standard input, a pipe) rather than a file of known size: std::getline
// grows its string until a newline comes, which a hostile or broken producer may
// never send. A line past the cap is an InputError naming the source and line.
#include <cstddef>
#include <istream>
#include <string>

namespace mapfw {

// Reads the next line into `line` (without its '\n'); false at the end of the input
// (a last line without '\n' is still returned). `number` is the line's 1-based number,
// for the error.
bool read_line_capped(std::istream& in, std::string& line, size_t max_bytes, const std::string& source, int number);

}  // namespace mapfw
