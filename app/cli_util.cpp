#include "cli_util.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "command_registry.hpp"
#include "mapfw/core/comma_list.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/generators.hpp"
#include "mapfw/core/map_io.hpp"

namespace mapfw::app {

namespace {
template <class Read>
auto whole(const std::string& text, Read read) -> std::optional<decltype(read(text, nullptr))> {
  size_t used = 0;
  try {
    const auto v = read(text, &used);
    if (used == text.size()) return v;
  } catch (const std::exception&) {  // not a number, or out of range
  }
  return std::nullopt;
}
}  // namespace

std::optional<int> whole_int(const std::string& text) {
  return whole(text, [](const std::string& t, size_t* used) { return std::stoi(t, used); });
}
std::optional<double> whole_double(const std::string& text) {
  return whole(text, [](const std::string& t, size_t* used) { return std::stod(t, used); });
}
std::optional<uint64_t> whole_uint64(const std::string& text) {
  return whole(text, [](const std::string& t, size_t* used) { return static_cast<uint64_t>(std::stoull(t, used)); });
}

std::optional<int64_t> whole_int64(const std::string& text) {
  return whole(text, [](const std::string& t, size_t* used) { return static_cast<int64_t>(std::stoll(t, used)); });
}

std::vector<std::string> split_list(const std::string& text, const std::string& what) {
  try {
    return split_comma_list(text, what);
  } catch (const std::invalid_argument& e) {
    throw CommandFailed(e.what(), 2);
  }
}

std::string Bound::text() const { return std::to_string(lo) + ".." + std::to_string(hi); }

CLI::Range within(Bound b) { return CLI::Range(b.lo, b.hi); }

std::string list_help(const std::string& help, Bound items) {
  return help + " (each " + items.text() + ", at most " + std::to_string(kMaxListValues) + " values)";
}

std::vector<int> parse_int_list(const std::string& text, const std::string& what, Bound items, int64_t max_values) {
  const std::vector<std::string> parts = split_list(text, what);
  // First every item's range, checked and counted; only then the values.
  std::vector<std::pair<int64_t, int64_t>> ranges;
  int64_t total = 0;
  for (const std::string& item : parts) {
    const size_t dash = item.find('-', 1);
    const std::optional<int64_t> lo = whole_int64(dash == std::string::npos ? item : item.substr(0, dash));
    const std::optional<int64_t> hi = dash == std::string::npos ? lo : whole_int64(item.substr(dash + 1));
    if (!lo || !hi || *hi < *lo) {
      throw CommandFailed(what + ": '" + item + "' is not an integer or range (expected e.g. 8,16,32 or 0-9)", 2);
    }
    if (*lo < items.lo || *hi > items.hi)
      throw CommandFailed(what + ": '" + item + "' lies outside " + items.text(), 2);
    total += *hi - *lo + 1;  // at most 2^32 per item, so no overflow over a list of command-line size
    if (total > max_values)
      throw CommandFailed(what + ": '" + text.substr(0, 64) + (text.size() > 64 ? "...'" : "'") + " holds more than " +
                              std::to_string(max_values) + " values",
                          2);
    ranges.emplace_back(*lo, *hi);
  }
  std::vector<int> out;
  out.reserve(static_cast<size_t>(total));
  for (const auto& [lo, hi] : ranges)
    for (int64_t v = lo; v <= hi; ++v) out.push_back(static_cast<int>(v));
  return out;
}

void ProgressLine::update(size_t done, size_t total, const std::string& extra) {
  if (total == 0) return;
  if (isatty(STDERR_FILENO)) {
    std::fprintf(stderr, "\r%s %zu/%zu (%.0f%%)%s%s", label_.c_str(), done, total, 100.0 * done / total,
                 extra.empty() ? "" : "  ", extra.c_str());
    drawn_ = true;
  } else {
    const int decile = static_cast<int>(10 * done / total);
    if (decile != last_decile_) {
      last_decile_ = decile;
      std::fprintf(stderr, "%s %zu/%zu (%d%%)%s%s\n", label_.c_str(), done, total, decile * 10,
                   extra.empty() ? "" : "  ", extra.c_str());
    }
  }
}

void ProgressLine::finish() {
  if (drawn_) std::fprintf(stderr, "\n");
  drawn_ = false;
}

MapSpec pick_map(const std::string& path, const std::string& option, const std::string& name) {
  auto maps = load_maps(path);
  if (maps.empty()) throw CommandFailed(option + ": '" + path + "' holds no map", 2);
  if (name.empty()) return std::move(maps.front());
  for (auto& m : maps)
    if (m.name == name) return std::move(m);
  throw CommandFailed("--map-name: no map '" + name + "' in " + path, 2);
}

std::vector<MapSpec> load_or_generate_maps(const std::string& maps_path, const std::string& family, int count, uint64_t seed) {
  if (!maps_path.empty()) {
    auto maps = load_maps(maps_path);
    if (count > 0 && static_cast<int>(maps.size()) > count) maps.resize(count);
    return maps;
  }
  if (family.empty()) throw CommandFailed("give --maps FILE or --family NAME", 2);
  try {
    return generate_family(family, count, seed);
  } catch (const std::invalid_argument& e) {
    throw CommandFailed(std::string("--family: ") + e.what(), 2);
  }
}

std::vector<MapSpec> training_maps(const std::string& maps_file, const std::string& families, int count, uint64_t seed) {
  std::vector<MapSpec> maps;
  if (!maps_file.empty()) {
    maps = load_maps(maps_file);
    if (count > 0 && static_cast<int>(maps.size()) > count) maps.resize(count);
  } else {
    for (const std::string& family : split_list(families, "--families")) {
      try {
        auto fam = generate_family(family, count, seed);
        maps.insert(maps.end(), fam.begin(), fam.end());
      } catch (const std::invalid_argument& e) {
        throw CommandFailed(std::string("--families: ") + e.what(), 2);
      }
    }
  }
  if (maps.empty()) throw CommandFailed("no maps to generate from", 2);
  return maps;
}

std::vector<std::vector<Action>> read_joint_actions(const std::string& path, int agents) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file");
  std::vector<std::vector<Action>> steps;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    std::vector<Action> step;
    if (line.find_first_of(" \t") == std::string::npos) {
      for (char c : line) {
        if (c < '0' || c > '4') throw InputError(path, lineno, std::string("action '") + c + "' is not 0-4");
        step.push_back(static_cast<Action>(c - '0'));
      }
    } else {
      std::istringstream ss(line);
      std::string tok;
      while (ss >> tok) {
        if (tok.size() != 1 || tok[0] < '0' || tok[0] > '4') throw InputError(path, lineno, "action '" + tok + "' is not 0-4");
        step.push_back(static_cast<Action>(tok[0] - '0'));
      }
    }
    if (static_cast<int>(step.size()) != agents)
      throw InputError(path, lineno, std::to_string(step.size()) + " actions for " + std::to_string(agents) + " agents");
    steps.push_back(std::move(step));
  }
  return steps;
}

std::string read_input_file(const std::string& option, const std::string& path, const std::string& what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw CommandFailed(option + " " + path + ": is a directory, not a file", 2);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CommandFailed(option + " " + path + ": cannot open " + what, 2);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace mapfw::app
