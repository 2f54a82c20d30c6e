#include "mapfw/core/map_io.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "mapfw/core/atomic_file.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/limits.hpp"

namespace mapfw {

namespace {

std::ifstream open_input(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file");
  return in;
}

// Writers format into memory and replace the file atomically: a reader never sees half a map.
template <class Format>
void write_output(const std::string& path, Format&& format) {
  std::ostringstream out;
  format(out);
  write_file_atomically(path, out.view());
}

std::string trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

int parse_header_int(const std::string& line, const std::string& key, const std::string& source, int lineno) {
  std::istringstream ss(line);
  std::string k;
  long value = -1;
  ss >> k >> value;
  if (k != key || !ss || value <= 0 || value > 1'000'000)
    throw InputError(source, lineno, "expected '" + key + " <positive integer>', got '" + line + "'");
  std::string rest;
  if (ss >> rest) throw InputError(source, lineno, "unexpected text after '" + key + "' value: '" + rest + "'");
  return static_cast<int>(value);
}

}  // namespace

// ---------------------------------------------------------------- MovingAI

Grid parse_movingai_map(std::istream& in, const std::string& source) {
  std::string line;
  int lineno = 0;
  auto next_line = [&](const char* what) {
    if (!std::getline(in, line)) throw InputError(source, lineno + 1, std::string("truncated header: missing ") + what);
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
  };
  next_line("'type'");
  if (trim(line).rfind("type", 0) != 0) throw InputError(source, lineno, "expected 'type octile', got '" + line + "'");
  next_line("'height'");
  const int height = parse_header_int(trim(line), "height", source, lineno);
  next_line("'width'");
  const int width = parse_header_int(trim(line), "width", source, lineno);
  next_line("'map'");
  if (trim(line) != "map") throw InputError(source, lineno, "expected 'map', got '" + line + "'");
  if (static_cast<int64_t>(height) * width > kMaxGridCells)
    throw InputError(source, lineno, "height " + std::to_string(height) + " x width " + std::to_string(width) +
                                         " is more than the " + std::to_string(kMaxGridCells) + " cells a map may have");
  // Grown row by row, never sized from the header: memory follows the bytes actually read.
  std::vector<uint8_t> free;
  for (int r = 0; r < height; ++r) {
    if (!std::getline(in, line))
      throw InputError(source, lineno + 1, "truncated map: expected " + std::to_string(height) + " rows, got " + std::to_string(r));
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (static_cast<int>(line.size()) != width)
      throw InputError(source, lineno, "row has " + std::to_string(line.size()) + " cells, header says width " + std::to_string(width));
    free.resize(free.size() + static_cast<size_t>(width));
    for (int c = 0; c < width; ++c) {
      const char ch = line[c];
      switch (ch) {
        case '.': case 'G': case 'S': free[static_cast<size_t>(r) * width + c] = 1; break;
        case '@': case 'O': case 'T': case 'W': free[static_cast<size_t>(r) * width + c] = 0; break;
        default:
          throw InputError(source, lineno, std::string("unknown map character '") + ch + "' at column " + std::to_string(c));
      }
    }
  }
  while (std::getline(in, line)) {
    ++lineno;
    if (!trim(line).empty()) throw InputError(source, lineno, "unexpected text after the last map row");
  }
  return Grid(height, width, std::move(free));
}

Grid read_movingai_map(const std::string& path) {
  auto in = open_input(path);
  return parse_movingai_map(in, path);
}

void write_movingai_map(const Grid& grid, std::ostream& out, char obstacle) {
  out << "type octile\nheight " << grid.rows() << "\nwidth " << grid.cols() << "\nmap\n";
  std::string row(grid.cols(), '.');
  for (int r = 0; r < grid.rows(); ++r) {
    for (int c = 0; c < grid.cols(); ++c) row[c] = grid.is_free(r, c) ? '.' : obstacle;
    out << row << '\n';
  }
}

void write_movingai_map(const Grid& grid, const std::string& path, char obstacle) {
  write_output(path, [&](std::ostream& out) { write_movingai_map(grid, out, obstacle); });
}

// ---------------------------------------------------------------- POGEMA ASCII

MapSpec parse_pogema_ascii(std::string_view text, const std::string& name, const std::string& source, int first_line) {
  // Rows are separated by any whitespace (POGEMA splits on it).
  std::vector<std::string> rows;
  std::vector<int> row_lines;
  int lineno = first_line;
  std::string current;
  for (size_t i = 0; i <= text.size(); ++i) {
    const char ch = i < text.size() ? text[i] : ' ';
    if (std::isspace(static_cast<unsigned char>(ch))) {
      if (!current.empty()) {
        rows.push_back(current);
        row_lines.push_back(lineno);
        current.clear();
      }
      if (ch == '\n') ++lineno;
    } else {
      current.push_back(ch);
    }
  }
  if (rows.empty()) throw InputError(source, first_line, "map '" + name + "' is empty");
  const int height = static_cast<int>(rows.size());
  const int64_t row_length = static_cast<int64_t>(rows[0].size());
  if (static_cast<int64_t>(rows.size()) * row_length > kMaxGridCells)
    throw InputError(source, first_line, "map '" + name + "' has more than the " + std::to_string(kMaxGridCells) +
                                             " cells a map may have");
  const int width = static_cast<int>(row_length);
  MapSpec spec;
  spec.name = name;
  std::vector<uint8_t> free(static_cast<size_t>(height) * width);
  bool pool_chars = false, letters = false;
  std::map<char, CellId> starts, targets;
  for (int r = 0; r < height; ++r) {
    if (static_cast<int>(rows[r].size()) != width)
      throw InputError(source, row_lines[r], "map '" + name + "': row has " + std::to_string(rows[r].size()) +
                                                 " cells, the first row has " + std::to_string(width));
    for (int c = 0; c < width; ++c) {
      const char ch = rows[r][c];
      const CellId v = r * width + c;
      free[v] = ch != '#';
      if (ch == '.' || ch == '#') continue;
      if (ch == '@' || ch == '$' || ch == '!') {
        pool_chars = true;
        if (ch == '@') spec.start_pool.push_back(v);
        if (ch == '$') spec.target_pool.push_back(v);
      } else if (ch >= 'a' && ch <= 'z') {
        letters = true;
        if (!starts.emplace(ch, v).second)
          throw InputError(source, row_lines[r], "map '" + name + "': start letter '" + std::string(1, ch) + "' appears twice");
      } else if (ch >= 'A' && ch <= 'Z') {
        letters = true;
        if (!targets.emplace(static_cast<char>(ch - 'A' + 'a'), v).second)
          throw InputError(source, row_lines[r], "map '" + name + "': target letter '" + std::string(1, ch) + "' appears twice");
      } else {
        throw InputError(source, row_lines[r], "map '" + name + "': unknown character '" + std::string(1, ch) + "' at column " + std::to_string(c));
      }
    }
  }
  if (pool_chars && letters)
    throw InputError(source, first_line, "map '" + name + "' mixes agent letters with '@ $ !' pool markers");
  if (letters) {
    for (const auto& [letter, cell] : starts) {
      auto it = targets.find(letter);
      if (it == targets.end())
        throw InputError(source, first_line, "map '" + name + "': agent '" + std::string(1, letter) + "' has a start but no target");
      spec.fixed_starts.push_back(cell);
      spec.fixed_targets.push_back(it->second);
    }
    if (targets.size() != starts.size())
      throw InputError(source, first_line, "map '" + name + "': a target letter has no matching start letter");
  }
  if (pool_chars) {
    spec.has_pools = true;
    // `.` cells belong to both pools (reference/pogema.md §1.3).
    for (int r = 0; r < height; ++r)
      for (int c = 0; c < width; ++c)
        if (rows[r][c] == '.') {
          spec.start_pool.push_back(r * width + c);
          spec.target_pool.push_back(r * width + c);
        }
    std::sort(spec.start_pool.begin(), spec.start_pool.end());
    std::sort(spec.target_pool.begin(), spec.target_pool.end());
  }
  spec.grid = Grid(height, width, std::move(free));
  return spec;
}

std::string to_pogema_ascii(const MapSpec& map) {
  const Grid& g = map.grid;
  std::string out;
  std::vector<char> cell(g.size());
  for (CellId v = 0; v < g.size(); ++v) cell[v] = g.is_free(v) ? (map.has_pools ? '!' : '.') : '#';
  if (map.has_pools) {
    std::vector<uint8_t> in_start(g.size()), in_target(g.size());
    for (CellId v : map.start_pool) in_start[v] = 1;
    for (CellId v : map.target_pool) in_target[v] = 1;
    for (CellId v = 0; v < g.size(); ++v) {
      if (!g.is_free(v)) continue;
      cell[v] = in_start[v] && in_target[v] ? '.' : in_start[v] ? '@' : in_target[v] ? '$' : '!';
    }
  }
  for (size_t i = 0; i < map.fixed_starts.size() && i < 26; ++i) {
    cell[map.fixed_starts[i]] = static_cast<char>('a' + i);
    cell[map.fixed_targets[i]] = static_cast<char>('A' + i);
  }
  for (int r = 0; r < g.rows(); ++r) {
    out.append(cell.begin() + static_cast<long>(r) * g.cols(), cell.begin() + static_cast<long>(r + 1) * g.cols());
    if (r + 1 < g.rows()) out.push_back('\n');
  }
  return out;
}

// ---------------------------------------------------------------- maps.yaml

std::vector<MapSpec> parse_maps_yaml(std::istream& in, const std::string& source) {
  // The subset written by POGEMA/pogema-toolbox: top-level `name: |-` (or `|`, `|+`)
  // followed by an indented literal block. Comments and blank lines between entries are ignored.
  std::vector<MapSpec> maps;
  std::string line;
  int lineno = 0;
  std::string pending_name;
  int pending_line = 0;
  std::string block;
  int block_first_line = 0;
  int indent = -1;
  auto flush = [&] {
    if (pending_name.empty()) return;
    if (block.empty()) throw InputError(source, pending_line, "map '" + pending_name + "' has an empty block");
    maps.push_back(parse_pogema_ascii(block, pending_name, source, block_first_line));
    pending_name.clear();
    block.clear();
    indent = -1;
  };
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string t = trim(line);
    const bool indented = !line.empty() && (line[0] == ' ' || line[0] == '\t');
    if (!pending_name.empty() && (indented || t.empty())) {
      if (t.empty()) continue;
      int ind = 0;
      while (ind < static_cast<int>(line.size()) && line[ind] == ' ') ++ind;
      if (indent < 0) {
        indent = ind;
        block_first_line = lineno;
      }
      if (ind < indent) throw InputError(source, lineno, "inconsistent indentation in the block of map '" + pending_name + "'");
      block += line.substr(indent);
      block.push_back('\n');
      continue;
    }
    if (t.empty() || t[0] == '#') continue;
    if (t == "---") continue;
    flush();
    const size_t colon = line.find(':');
    if (indented || colon == std::string::npos)
      throw InputError(source, lineno, "expected 'name: |-' starting a map block, got '" + t + "'");
    std::string name = trim(std::string_view(line).substr(0, colon));
    if (name.size() >= 2 && (name.front() == '"' || name.front() == '\'') && name.back() == name.front())
      name = name.substr(1, name.size() - 2);
    const std::string value = trim(std::string_view(line).substr(colon + 1));
    if (value != "|-" && value != "|" && value != "|+")
      throw InputError(source, lineno, "map '" + name + "': expected a literal block ('|-'), got '" + value + "'");
    if (name.empty()) throw InputError(source, lineno, "map without a name");
    pending_name = name;
    pending_line = lineno;
  }
  flush();
  if (maps.empty()) throw InputError(source, 0, "no maps found");
  return maps;
}

std::vector<MapSpec> read_maps_yaml(const std::string& path) {
  auto in = open_input(path);
  return parse_maps_yaml(in, path);
}

void write_maps_yaml(const std::vector<MapSpec>& maps, std::ostream& out) {
  for (const auto& m : maps) {
    out << m.name << ": |-\n";
    std::istringstream rows(to_pogema_ascii(m));
    std::string row;
    while (std::getline(rows, row)) out << "  " << row << '\n';
  }
}

void write_maps_yaml(const std::vector<MapSpec>& maps, const std::string& path) {
  write_output(path, [&](std::ostream& out) { write_maps_yaml(maps, out); });
}

std::vector<MapSpec> load_maps(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string ext = p.extension().string();
  if (ext == ".yaml" || ext == ".yml") return read_maps_yaml(path);
  if (ext == ".map") {
    MapSpec spec;
    spec.name = p.stem().string();
    spec.grid = read_movingai_map(path);
    return {std::move(spec)};
  }
  throw InputError(path, 0, "unknown map file type (expected .map or maps.yaml)");
}

}  // namespace mapfw
