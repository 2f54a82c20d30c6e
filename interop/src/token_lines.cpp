#include "mapfw/interop/token_lines.hpp"

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "mapfw/core/errors.hpp"

namespace mapfw::interop {

std::vector<uint8_t> read_token_lines(const std::string& path, int vocab) {
  constexpr int kSeq = 256;
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open");
  std::vector<uint8_t> out;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream fields(line);
    std::string field;
    int count = 0;
    while (fields >> field) {
      if (++count > kSeq) throw InputError(path, number, "more than 256 tokens");
      char* end = nullptr;
      errno = 0;
      const long v = std::strtol(field.c_str(), &end, 10);
      if (*end != '\0' || errno != 0 || v < 0 || v >= vocab)
        throw InputError(path, number, "token " + std::to_string(count) + " '" + field + "' is not an id in 0.." +
                                           std::to_string(vocab - 1));
      out.push_back(static_cast<uint8_t>(v));
    }
    if (count != kSeq) throw InputError(path, number, std::to_string(count) + " tokens, expected 256");
  }
  if (out.empty()) throw InputError(path, 0, "no observations");
  return out;
}

}  // namespace mapfw::interop
