#include "mapfw/core/line_reader.hpp"

#include "mapfw/core/errors.hpp"

namespace mapfw {

bool read_line_capped(std::istream& in, std::string& line, size_t max_bytes, const std::string& source, int number) {
  line.clear();
  std::streambuf* buffer = in.rdbuf();
  if (!in.good() || !buffer) return false;
  for (;;) {
    const int c = buffer->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      in.setstate(std::ios::eofbit);
      return !line.empty();
    }
    if (c == '\n') return true;
    if (line.size() >= max_bytes)
      throw InputError(source, number, "line longer than " + std::to_string(max_bytes) + " bytes (is this the right input?)");
    line.push_back(static_cast<char>(c));
  }
}

}  // namespace mapfw
