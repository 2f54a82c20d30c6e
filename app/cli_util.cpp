#include "cli_util.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>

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
    throw CommandFailed(e.what(), ExitCode::Usage);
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
      throw CommandFailed(what + ": '" + item + "' is not an integer or range (expected e.g. 8,16,32 or 0-9)", ExitCode::Usage);
    }
    if (*lo < items.lo || *hi > items.hi)
      throw CommandFailed(what + ": '" + item + "' lies outside " + items.text(), ExitCode::Usage);
    total += *hi - *lo + 1;  // at most 2^32 per item, so no overflow over a list of command-line size
    if (total > max_values)
      throw CommandFailed(what + ": '" + text.substr(0, 64) + (text.size() > 64 ? "...'" : "'") + " holds more than " +
                              std::to_string(max_values) + " values", ExitCode::Usage);
    ranges.emplace_back(*lo, *hi);
  }
  std::vector<int> out;
  out.reserve(static_cast<size_t>(total));
  for (const auto& [lo, hi] : ranges)
    for (int64_t v = lo; v <= hi; ++v) out.push_back(static_cast<int>(v));
  return out;
}

namespace {
CLI::Validator number_check(const std::string& words, bool (*ok)(double)) {
  return CLI::Validator(
      [words, ok](std::string& text) -> std::string {
        const std::optional<double> v = whole_double(text);
        if (!v) return "'" + text + "' is not a number";
        return ok(*v) ? std::string() : "'" + text + "': " + words;
      },
      "", "");
}
}  // namespace

CLI::Validator positive_number() {
  return number_check("must be above 0", [](double v) { return v > 0; });
}
CLI::Validator non_negative_number() {
  return number_check("must be 0 or more", [](double v) { return v >= 0; });
}

std::string nearest_name(const std::string& typed, const std::vector<std::string>& names) {
  // Edit distance with transpositions (optimal string alignment): "gne" is one step from "gen".
  auto distance = [](const std::string& a, const std::string& b) {
    std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
    for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
    for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
    for (size_t i = 1; i <= a.size(); ++i)
      for (size_t j = 1; j <= b.size(); ++j) {
        d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
        if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    return d[a.size()][b.size()];
  };
  std::string best;
  size_t best_distance = std::string::npos;
  for (const auto& name : names) {
    const size_t d = distance(typed, name);
    if (d < best_distance) best_distance = d, best = name;
  }
  // A typo is a letter or two, or a prefix ("sub" -> "submit").
  const bool prefix = !best.empty() && typed.size() >= 2 && best.rfind(typed, 0) == 0;
  return best_distance <= std::max<size_t>(1, std::min<size_t>(2, typed.size() / 3)) || prefix ? best : "";
}

namespace {
double monotonic_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
// "ETA 1m20s" from the rate so far, `work` (0 to 1) done in `elapsed_s`; "" before there is one.
std::string eta(double work, double elapsed_s) {
  if (work <= 0 || work >= 1 || elapsed_s <= 0) return "";
  const double left = elapsed_s / work * (1 - work);
  const long s = static_cast<long>(left + 0.5);
  char buf[48];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "ETA %ldh%02ldm", s / 3600, s / 60 % 60);
  else if (s >= 60) std::snprintf(buf, sizeof buf, "ETA %ldm%02lds", s / 60, s % 60);
  else std::snprintf(buf, sizeof buf, "ETA %lds", s);
  return buf;
}
}  // namespace

ProgressLine::ProgressLine(std::string label)
    : label_(std::move(label)), terminal_(isatty(STDERR_FILENO) != 0), start_s_(monotonic_s()), last_line_s_(start_s_) {}

void ProgressLine::update(size_t done, size_t total, const std::string& extra) {
  if (total == 0) return;
  update_work(static_cast<double>(done) / static_cast<double>(total), done, total, extra);
}

void ProgressLine::update_work(double work, size_t done, size_t total, const std::string& extra) {
  if (total == 0) return;
  work = std::clamp(work, 0.0, 1.0);
  const double now = monotonic_s();
  const bool end = done >= total;
  // Updates come after every simulator step of a fast solver: what is not drawn is decided before
  // any text is made, and a terminal is redrawn at most ten times a second.
  const int decile = static_cast<int>(10 * work);
  const bool draw = terminal_ ? end || last_draw_s_ < 0 || now - last_draw_s_ >= 0.1
                              // The end always gets its line, even where the work reached its
                              // last tenth before the count did.
                              : decile != last_decile_ || (end && !ended_) || now - last_line_s_ >= 5.0;
  if (!draw) return;
  std::string tail = extra;
  const std::string left = end ? "" : eta(work, now - start_s_);
  if (!left.empty()) tail += (tail.empty() ? "" : ", ") + left;
  if (terminal_) {
    last_draw_s_ = now;
    std::fprintf(stderr, "\r%s %zu/%zu (%.0f%%)%s%s\033[K", label_.c_str(), done, total, 100.0 * work,
                 tail.empty() ? "" : "  ", tail.c_str());
    drawn_ = true;
  } else {
    last_decile_ = decile;
    ended_ = ended_ || end;
    last_line_s_ = now;
    std::fprintf(stderr, "%s %zu/%zu (%.0f%%)%s%s\n", label_.c_str(), done, total, 100.0 * work,
                 tail.empty() ? "" : "  ", tail.c_str());
  }
}

void ProgressLine::finish() {
  if (drawn_) std::fprintf(stderr, "\n");
  drawn_ = false;
}

MapSpec pick_map(const std::string& path, const std::string& option, const std::string& name) {
  auto maps = load_maps(path);
  if (maps.empty()) throw CommandFailed(option + ": '" + path + "' holds no map", ExitCode::Usage);
  if (name.empty()) return std::move(maps.front());
  for (auto& m : maps)
    if (m.name == name) return std::move(m);
  throw CommandFailed("--map-name: no map '" + name + "' in " + path, ExitCode::Usage);
}

std::vector<MapSpec> load_or_generate_maps(const std::string& maps_path, const std::string& family, int count, uint64_t seed) {
  if (!maps_path.empty()) {
    auto maps = load_maps(maps_path);
    if (count > 0 && static_cast<int>(maps.size()) > count) maps.resize(count);
    return maps;
  }
  if (family.empty()) throw CommandFailed("give --maps FILE or --family NAME", ExitCode::Usage);
  try {
    return generate_family(family, count, seed);
  } catch (const std::invalid_argument& e) {
    throw CommandFailed(std::string("--family: ") + e.what(), ExitCode::Usage);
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
        throw CommandFailed(std::string("--families: ") + e.what(), ExitCode::Usage);
      }
    }
  }
  if (maps.empty()) throw CommandFailed("no maps to generate from", ExitCode::Usage);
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
    throw CommandFailed(option + " " + path + ": is a directory, not a file", ExitCode::Usage);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CommandFailed(option + " " + path + ": cannot open " + what, ExitCode::Usage);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace mapfw::app
