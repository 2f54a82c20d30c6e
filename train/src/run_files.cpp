// Cutting a run's metrics.csv and train.log back to a checkpoint's step (run_files.hpp).
#include "mapfw/train/run_files.hpp"

#include <charconv>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "mapfw/core/atomic_file.hpp"
#include "mapfw/core/errors.hpp"

namespace mapfw::train {

namespace fs = std::filesystem;

namespace {

// The file's complete lines (each with its newline) and whether a last, unterminated one was dropped.
std::vector<std::string> complete_lines(const fs::path& path, bool& had_partial) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, "cannot be read");
  std::ostringstream all;
  all << in.rdbuf();
  const std::string text = all.str();
  std::vector<std::string> lines;
  size_t begin = 0;
  while (begin < text.size()) {
    const size_t end = text.find('\n', begin);
    if (end == std::string::npos) break;
    lines.push_back(text.substr(begin, end + 1 - begin));
    begin = end + 1;
  }
  had_partial = begin < text.size();
  return lines;
}

// The whole number at the start of `text` if one of `stops` follows it.
std::optional<int64_t> leading_number(std::string_view text, std::string_view stops) {
  int64_t value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr == text.data() || ptr == text.data() + text.size()) return std::nullopt;
  if (stops.find(*ptr) == std::string_view::npos) return std::nullopt;
  return value;
}

int64_t rewrite(const fs::path& path, const std::vector<std::string>& lines, size_t kept, bool had_partial) {
  const int64_t cut = static_cast<int64_t>(lines.size() - kept) + (had_partial ? 1 : 0);
  if (cut == 0) return 0;
  AtomicFile out(path);
  for (size_t i = 0; i < kept; ++i) out.write(lines[i]);
  out.commit();
  return cut;
}

}  // namespace

int64_t trim_metrics_to_step(const fs::path& metrics_csv, int64_t step) {
  if (!fs::exists(metrics_csv)) return 0;
  bool had_partial = false;
  const auto lines = complete_lines(metrics_csv, had_partial);
  size_t kept = lines.empty() ? 0 : 1;  // the header
  while (kept < lines.size()) {
    const auto row_step = leading_number(lines[kept], ",");
    if (!row_step || *row_step > step) break;
    ++kept;
  }
  return rewrite(metrics_csv, lines, kept, had_partial);
}

int64_t trim_log_to_step(const fs::path& train_log, int64_t step) {
  if (!fs::exists(train_log)) return 0;
  bool had_partial = false;
  const auto lines = complete_lines(train_log, had_partial);
  size_t kept = 0;
  for (; kept < lines.size(); ++kept) {
    // "step N/M | ..." (progress) and "eval step N | ..." or "eval step N (final) | ..."
    std::string_view line = lines[kept];
    if (line.rfind("eval ", 0) == 0) line.remove_prefix(5);
    if (line.rfind("step ", 0) != 0) continue;
    line.remove_prefix(5);
    const auto logged = leading_number(line, "/ ");
    if (logged && *logged > step) break;
  }
  return rewrite(train_log, lines, kept, had_partial);
}

}  // namespace mapfw::train
