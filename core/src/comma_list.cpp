#include "mapfw/core/comma_list.hpp"

#include <stdexcept>

namespace mapfw {

std::vector<std::string> split_comma_list(const std::string& text, const std::string& what) {
  if (text.empty()) throw std::invalid_argument(what + ": empty list");
  std::vector<std::string> items;
  size_t pos = 0;
  while (true) {
    const size_t comma = text.find(',', pos);
    items.push_back(text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos));
    if (items.back().empty())
      throw std::invalid_argument(what + ": empty item in '" + text + "' (a comma list, e.g. a,b,c)");
    if (comma == std::string::npos) return items;
    pos = comma + 1;
  }
}

}  // namespace mapfw
