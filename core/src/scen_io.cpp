#include "mapfw/core/scen_io.hpp"

#include <charconv>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "mapfw/core/atomic_file.hpp"
#include "mapfw/core/errors.hpp"

namespace mapfw {

std::vector<ScenEntry> parse_scen(std::istream& in, const std::string& source) {
  std::vector<ScenEntry> entries;
  std::string line;
  int lineno = 0;
  if (!std::getline(in, line)) throw InputError(source, 1, "empty scenario file (expected 'version 1')");
  ++lineno;
  {
    std::istringstream ss(line);
    std::string word, version;
    ss >> word >> version;
    if (word != "version") throw InputError(source, lineno, "expected 'version 1', got '" + line + "'");
  }
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    // Tab-separated; the map file name may not contain tabs.
    std::vector<std::string> fields;
    std::string field;
    std::istringstream ss(line);
    while (std::getline(ss, field, '\t')) fields.push_back(field);
    if (fields.size() == 1) {  // some files use spaces
      fields.clear();
      std::istringstream ws(line);
      while (ws >> field) fields.push_back(field);
    }
    if (fields.size() != 9)
      throw InputError(source, lineno, "expected 9 fields (bucket map width height sx sy gx gy length), got " + std::to_string(fields.size()));
    // A whole int or an error naming the field: never truncated (2^32 + 6 is not 6).
    auto to_int = [&](const std::string& s, const char* what) {
      int v = 0;
      const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
      if (s.empty() || end != s.data() + s.size() || ec != std::errc())
        throw InputError(source, lineno, std::string("bad number for ") + what + ": '" + s + "'" +
                                             (ec == std::errc::result_out_of_range ? " (out of range)" : ""));
      return v;
    };
    ScenEntry e;
    e.bucket = to_int(fields[0], "bucket");
    e.map_file = fields[1];
    e.width = to_int(fields[2], "width");
    e.height = to_int(fields[3], "height");
    e.start = {to_int(fields[5], "start y"), to_int(fields[4], "start x")};
    e.goal = {to_int(fields[7], "goal y"), to_int(fields[6], "goal x")};
    try {
      size_t pos = 0;
      e.optimal_length = std::stod(fields[8], &pos);
      if (pos != fields[8].size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw InputError(source, lineno, "bad number for optimal length: '" + fields[8] + "'");
    }
    entries.push_back(std::move(e));
  }
  return entries;
}

std::vector<ScenEntry> read_scen(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file");
  return parse_scen(in, path);
}

void write_scen(const std::vector<ScenEntry>& entries, std::ostream& out) {
  out << "version 1\n";
  for (const auto& e : entries)
    out << e.bucket << '\t' << e.map_file << '\t' << e.width << '\t' << e.height << '\t' << e.start.col << '\t'
        << e.start.row << '\t' << e.goal.col << '\t' << e.goal.row << '\t' << std::setprecision(10) << e.optimal_length
        << '\n';
}

void write_scen(const std::vector<ScenEntry>& entries, const std::string& path) {
  std::ostringstream out;
  write_scen(entries, out);
  write_file_atomically(path, out.view());  // a reader never sees half a scenario
}

}  // namespace mapfw
