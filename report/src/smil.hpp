#pragma once
// Small SMIL/SVG text helpers shared by the episode renderer's parts (internal).
#include <cstdio>
#include <string>

namespace mapfw::report::smil {

// Appends ";v" (or "v" for the first value) to an SMIL value list.
inline void add_value(std::string& list, size_t index, const std::string& v) {
  if (index) list.push_back(';');
  list += v;
}

// A looping animation of one attribute; discrete ones hold each value for an
// equal share of `dur` (one step when there is one value per step).
inline std::string animate(const char* attribute, const std::string& values, const std::string& dur,
                           bool discrete = false) {
  return "<animate attributeName=\"" + std::string(attribute) + "\"" + (discrete ? " calcMode=\"discrete\"" : "") +
         " dur=\"" + dur + "\" values=\"" + values + "\" repeatCount=\"indefinite\"/>";
}

// Distinct hues for many agents: golden-angle steps around the colour wheel.
inline std::string agent_color(size_t i) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "hsl(%d,70%%,%d%%)", static_cast<int>(i * 137.508) % 360, 40 + static_cast<int>(i % 3) * 8);
  return buf;
}

// A length in user units, two decimals at most ("0.25", "12").
inline std::string units(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  std::string s = buf;
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

}  // namespace mapfw::report::smil
