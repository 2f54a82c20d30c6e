// Why a check before std::regex, and what it refuses: see the comment on check_name_pattern.
#include "name_pattern.hpp"

#include <cctype>
#include <vector>

#include "mapfw/core/errors.hpp"

namespace mapfw::eval::detail {
namespace {

// A name pattern comes from a config file, and std::regex (like Python's re) backtracks: a
// pattern with stacked or nested repetition ("m*****", "(a*)*") takes exponential time on a
// plain map name. Both forms are refused before compiling (Python refuses the first as
// "multiple repeat" too); so are long patterns, repeat counts past kMaxRepeatCount and
// backreferences.
constexpr size_t kMaxPatternLength = 256;
constexpr long kMaxRepeatCount = 1000;

void check_name_pattern(const std::string& p, const std::string& source, const std::string& what) {
  auto refuse = [&](const std::string& why) {
    throw InputError(source, 0, "invalid " + what + " '" + p.substr(0, 64) + (p.size() > 64 ? "..." : "") + "': " + why);
  };
  if (p.size() > kMaxPatternLength) refuse("longer than " + std::to_string(kMaxPatternLength) + " characters");
  std::vector<bool> group_repeats;  // per open group: does its body repeat something?
  bool after_atom = false, after_quantifier = false, after_lazy = false, closed_repeating_group = false;
  for (size_t i = 0; i < p.size(); ++i) {
    const char c = p[i];
    const bool is_quantifier = c == '*' || c == '+' || c == '?' || c == '{';
    if (is_quantifier) {
      if (c == '?' && after_quantifier && !after_lazy) {  // lazy form of the previous quantifier
        after_lazy = true;
        continue;
      }
      if (after_quantifier) refuse("a repetition of a repetition (e.g. '**')");
      if (closed_repeating_group) refuse("a repeated group that repeats inside (nested repetition)");
      if (c == '{') {
        const size_t end = p.find('}', i);
        if (end == std::string::npos) refuse("'{' without '}'");
        long number = 0;
        for (size_t k = i + 1; k < end; ++k) {
          if (p[k] == ',') {
            number = 0;
          } else if (std::isdigit(static_cast<unsigned char>(p[k]))) {
            number = number * 10 + (p[k] - '0');
            if (number > kMaxRepeatCount) refuse("a repeat count above " + std::to_string(kMaxRepeatCount));
          } else {
            refuse("a malformed {n,m}");
          }
        }
        i = end;
      }
      if (after_atom && !group_repeats.empty()) group_repeats.back() = true;
      after_quantifier = true, after_lazy = false, after_atom = false, closed_repeating_group = false;
      continue;
    }
    after_quantifier = false, closed_repeating_group = false, after_atom = true;
    if (c == '\\') {
      // A backreference (\1) never helps to pick map names, and libstdc++ reads its number
      // without an overflow check.
      if (i + 1 < p.size() && std::isdigit(static_cast<unsigned char>(p[i + 1]))) refuse("a backreference");
      ++i;  // the escaped character is one atom
    } else if (c == '[') {
      size_t k = i + 1;
      if (k < p.size() && p[k] == '^') ++k;
      if (k < p.size() && p[k] == ']') ++k;
      while (k < p.size() && p[k] != ']') k += p[k] == '\\' ? 2 : 1;
      i = k;
    } else if (c == '(') {
      group_repeats.push_back(false);
      after_atom = false;
    } else if (c == ')') {
      if (!group_repeats.empty()) {
        closed_repeating_group = group_repeats.back();
        group_repeats.pop_back();
        if (closed_repeating_group && !group_repeats.empty()) group_repeats.back() = true;
      }
    } else if (c == '|') {
      after_atom = false;
    }
  }
}

}  // namespace

std::regex compile_name_pattern(const std::string& pattern, const std::string& source, const std::string& what) {
  check_name_pattern(pattern, source, what);
  try {
    return std::regex(pattern, std::regex::ECMAScript);
  } catch (const std::regex_error& e) {
    throw InputError(source, 0, "invalid " + what + " '" + pattern + "': " + e.what());
  }
}

}  // namespace mapfw::eval::detail
