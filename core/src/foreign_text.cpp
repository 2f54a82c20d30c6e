#include "mapfw/core/foreign_text.hpp"

namespace mapfw {

std::string foreign_text(std::string_view bytes, size_t max_bytes) {
  static const char* hex = "0123456789abcdef";
  const std::string_view shown = bytes.substr(0, max_bytes);
  std::string out = "'";
  for (const char c : shown) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\'' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u >= 0x20 && u < 0x7f) {
      out += c;
    } else {
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 15];
    }
  }
  out += '\'';
  if (shown.size() < bytes.size()) out += "... (" + std::to_string(bytes.size()) + " bytes)";
  return out;
}

std::string shown_name(std::string_view name, size_t max_bytes) {
  for (const char c : name)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) return foreign_text(name, max_bytes);
  return name.size() <= max_bytes ? std::string(name) : foreign_text(name, max_bytes);
}

}  // namespace mapfw
