#include "mapfw/eval/suite_maps.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <stdexcept>

#include "mapfw/core/errors.hpp"
#include "mapfw/core/map_io.hpp"

namespace mapfw::eval {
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
        for (size_t k = i + 1; k < end; ++k) {
          if (!std::isdigit(static_cast<unsigned char>(p[k])) && p[k] != ',') refuse("a malformed {n,m}");
        }
        long number = 0;
        for (size_t k = i + 1; k < end; ++k) {
          number = p[k] == ',' ? 0 : number * 10 + (p[k] - '0');
          if (number > kMaxRepeatCount) refuse("a repeat count above " + std::to_string(kMaxRepeatCount));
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

std::regex compile_name_pattern(const std::string& pattern, const std::string& source, const std::string& what) {
  check_name_pattern(pattern, source, what);
  try {
    return std::regex(pattern, std::regex::ECMAScript);
  } catch (const std::regex_error& e) {
    throw InputError(source, 0, "invalid " + what + " '" + pattern + "': " + e.what());
  }
}

}  // namespace

std::vector<MapSpec> select_by_name(const std::vector<MapSpec>& maps, const std::string& pattern,
                                    const std::string& source) {
  const std::regex re = compile_name_pattern(pattern, source, "map name pattern");
  std::vector<MapSpec> out;
  for (const auto& m : maps)
    if (std::regex_match(m.name, re)) out.push_back(m);
  return out;
}

std::vector<MapSpec> crop_tiles(const MapSpec& map, int rows, int cols) {
  const Grid& g = map.grid;
  if (rows < 1 || cols < 1 || g.rows() < rows || g.cols() < cols)
    throw std::invalid_argument("map '" + map.name + "' (" + std::to_string(g.rows()) + "x" + std::to_string(g.cols()) +
                                ") is smaller than one " + std::to_string(rows) + "x" + std::to_string(cols) + " tile");
  const int tiles_down = g.rows() / rows, tiles_across = g.cols() / cols;
  std::vector<MapSpec> out;
  for (int ty = 0; ty < tiles_down; ++ty)
    for (int tx = 0; tx < tiles_across; ++tx) {
      std::vector<uint8_t> free(static_cast<size_t>(rows) * cols);
      for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) free[static_cast<size_t>(r) * cols + c] = g.is_free(ty * rows + r, tx * cols + c);
      MapSpec tile;
      char suffix[16];
      std::snprintf(suffix, sizeof suffix, "_%02d", ty * tiles_across + tx);
      tile.name = map.name + suffix;
      tile.grid = Grid(rows, cols, std::move(free));
      out.push_back(std::move(tile));
    }
  return out;
}

std::vector<MapSpec> pick_evenly(const std::vector<MapSpec>& maps, int count) {
  if (count <= 0 || count >= static_cast<int>(maps.size())) return maps;
  std::vector<MapSpec> out;
  for (int i = 0; i < count; ++i) out.push_back(maps[static_cast<size_t>(i) * maps.size() / count]);
  return out;
}

std::vector<MapSpec> load_map_folder(const std::string& dir, const std::string& pattern) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir, 0, "not a folder of .map files");
  const std::regex re = compile_name_pattern(pattern, dir, "file name pattern");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && entry.path().extension() == ".map" &&
        std::regex_match(entry.path().filename().string(), re))
      files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  std::vector<MapSpec> out;
  for (const auto& f : files) {
    auto maps = load_maps(f.string());
    out.insert(out.end(), maps.begin(), maps.end());
  }
  return out;
}

}  // namespace mapfw::eval
