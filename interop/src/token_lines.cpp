#include "mapfw/interop/token_lines.hpp"

#include <fstream>

#include "mapfw/core/errors.hpp"
#include "mapfw/core/foreign_text.hpp"
#include "mapfw/core/line_reader.hpp"

namespace mapfw::interop {

bool parse_token_line(const std::string& line, const std::string& path, int number, int vocab, std::vector<uint8_t>& out) {
  constexpr int kSeq = 256;
  // Fields are runs of digits separated by spaces or tabs; every other byte (a NUL, a sign,
  // a letter, a form feed) is refused where it stands, so no byte of a line goes unread.
  int count = 0;
  size_t i = 0;
  while (i < line.size()) {
    if (line[i] == ' ' || line[i] == '\t') {
      ++i;
      continue;
    }
    const size_t start = i;
    long v = 0;
    while (i < line.size() && line[i] >= '0' && line[i] <= '9') {
      if (v < vocab) v = v * 10 + (line[i] - '0');  // stays small: past vocab it is refused anyway
      ++i;
    }
    const bool separated = i == line.size() || line[i] == ' ' || line[i] == '\t';
    if (i == start || !separated) {
      const size_t bad = i;  // the first byte that is neither a digit nor a separator
      throw InputError(path, number, "column " + std::to_string(bad + 1) + ": byte " +
                                         foreign_text(line.substr(bad, 1)) + " in token " + std::to_string(count + 1) +
                                         " (a token id is digits, separated by spaces or tabs)");
    }
    if (++count > kSeq) throw InputError(path, number, "column " + std::to_string(start + 1) + ": more than 256 tokens");
    if (v >= vocab)
      throw InputError(path, number, "column " + std::to_string(start + 1) + ": token " + std::to_string(count) + " " +
                                         foreign_text(line.substr(start, i - start), 16) + " is not an id in 0.." +
                                         std::to_string(vocab - 1));
    out.push_back(static_cast<uint8_t>(v));
  }
  if (count == 0) return false;  // a blank line
  if (count != kSeq) throw InputError(path, number, std::to_string(count) + " tokens, expected 256");
  return true;
}

std::vector<uint8_t> read_token_lines(const std::string& path, int vocab) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open");
  std::vector<uint8_t> out;
  std::string line;
  int number = 0;
  while (read_line_capped(in, line, kMaxObservationLineBytes, path, number + 1)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // a file written on Windows
    parse_token_line(line, path, number, vocab, out);
  }
  if (out.empty()) throw InputError(path, 0, "no observations");
  return out;
}

}  // namespace mapfw::interop
