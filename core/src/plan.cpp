#include "mapfw/core/plan.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <climits>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "mapfw/core/errors.hpp"

namespace mapfw {

namespace {
std::string at(const Grid& g, CellId v) {
  if (v < 0 || v >= g.size()) return "(invalid cell " + std::to_string(v) + ")";
  const Cell c = g.cell(v);
  return "(row " + std::to_string(c.row) + ", col " + std::to_string(c.col) + ")";
}
}  // namespace

std::vector<Violation> validate_solution(const Grid& grid, const Instance& inst, const Solution& sol, size_t max_violations) {
  std::vector<Violation> out;
  auto add = [&](Violation v) {
    if (out.size() < max_violations) out.push_back(std::move(v));
  };
  using K = Violation::Kind;
  const int n = inst.size();
  if (sol.empty()) {
    add({K::Empty, -1, -1, -1, kNoCell, "the plan has no timesteps"});
    return out;
  }
  for (size_t t = 0; t < sol.size(); ++t)
    if (static_cast<int>(sol[t].size()) != n) {
      add({K::WrongAgentCount, -1, -1, static_cast<int>(t), kNoCell,
           "timestep " + std::to_string(t) + " has " + std::to_string(sol[t].size()) + " agents, the instance " + std::to_string(n)});
      return out;
    }
  for (int i = 0; i < n; ++i) {
    if (sol.front()[i] != inst.starts[i])
      add({K::StartMismatch, i, -1, 0, sol.front()[i], "agent " + std::to_string(i) + " starts at " + at(grid, sol.front()[i]) + ", its start is " + at(grid, inst.starts[i])});
    if (sol.back()[i] != inst.goals[i])
      add({K::GoalMismatch, i, -1, static_cast<int>(sol.size() - 1), sol.back()[i],
           "agent " + std::to_string(i) + " ends at " + at(grid, sol.back()[i]) + ", its goal is " + at(grid, inst.goals[i])});
  }
  std::unordered_map<CellId, int> occupied;
  for (size_t t = 0; t < sol.size(); ++t) {
    occupied.clear();
    for (int i = 0; i < n; ++i) {
      const CellId v = sol[t][i];
      const int ti = static_cast<int>(t);
      if (!grid.is_free(v)) {
        add({K::Obstacle, i, -1, ti, v, "agent " + std::to_string(i) + " is on a blocked or invalid cell " + at(grid, v) + " at t=" + std::to_string(t)});
        continue;
      }
      auto [it, fresh] = occupied.emplace(v, i);
      if (!fresh)
        add({K::VertexConflict, it->second, i, ti, v,
             "agents " + std::to_string(it->second) + " and " + std::to_string(i) + " share " + at(grid, v) + " at t=" + std::to_string(t)});
      if (t == 0) continue;
      const CellId u = sol[t - 1][i];
      if (grid.is_free(u) && grid.action_between(u, v) < 0)
        add({K::NotAdjacent, i, -1, ti, v, "agent " + std::to_string(i) + " jumps from " + at(grid, u) + " to " + at(grid, v) + " at t=" + std::to_string(t)});
    }
    if (t == 0) continue;
    // Swap: i moves u->v while the agent at v moves v->u.
    std::unordered_map<CellId, int> before;
    for (int i = 0; i < n; ++i) before.emplace(sol[t - 1][i], i);
    for (int i = 0; i < n; ++i) {
      const CellId u = sol[t - 1][i], v = sol[t][i];
      if (u == v) continue;
      auto it = before.find(v);
      if (it == before.end() || it->second <= i) continue;
      const int j = it->second;
      if (sol[t][j] == u)
        add({K::SwapConflict, i, j, static_cast<int>(t), v,
             "agents " + std::to_string(i) + " and " + std::to_string(j) + " swap " + at(grid, u) + " and " + at(grid, v) + " at t=" + std::to_string(t)});
    }
  }
  return out;
}

PlanCost plan_cost(const Instance& inst, const Solution& sol) {
  PlanCost c;
  if (sol.empty()) return c;
  const int T = static_cast<int>(sol.size()) - 1;
  for (int i = 0; i < inst.size(); ++i) {
    int arrive = T;
    while (arrive > 0 && sol[arrive - 1][i] == inst.goals[i]) --arrive;
    if (sol[T][i] != inst.goals[i]) arrive = T;
    c.soc += arrive;
    c.makespan = std::max(c.makespan, arrive);
    for (int t = 0; t < T; ++t) c.sum_of_loss += !(sol[t][i] == inst.goals[i] && sol[t + 1][i] == inst.goals[i]);
  }
  return c;
}

Solution paths_to_solution(const std::vector<std::vector<CellId>>& paths) {
  size_t len = 0;
  for (const auto& p : paths) len = std::max(len, p.size());
  Solution sol(len, Config(paths.size()));
  for (size_t i = 0; i < paths.size(); ++i)
    for (size_t t = 0; t < len; ++t) sol[t][i] = paths[i].empty() ? kNoCell : paths[i][std::min(t, paths[i].size() - 1)];
  return sol;
}

std::vector<std::vector<CellId>> solution_to_paths(const Solution& sol, int agents) {
  std::vector<std::vector<CellId>> paths(agents);
  for (const auto& config : sol)
    for (int i = 0; i < agents; ++i) paths[i].push_back(config[i]);
  return paths;
}

void write_lacam_plan(const Grid& grid, const Solution& sol, std::ostream& out, const PlanFileHeader& header) {
  for (const auto& [k, v] : header.fields) out << k << '=' << v << '\n';
  out << "solution=\n";
  for (size_t t = 0; t < sol.size(); ++t) {
    out << t << ':';
    for (CellId v : sol[t]) {
      const Cell c = grid.cell(v);
      out << '(' << c.col << ',' << c.row << "),";
    }
    out << '\n';
  }
}

namespace {

// A small cursor over one line / one buffer for the two plan formats.
struct Cursor {
  const std::string& s;
  size_t i = 0;
  const std::string& source;
  int line;
  void skip_ws() {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) {
      if (s[i] == '\n') ++line;
      ++i;
    }
  }
  bool eat(char c) {
    skip_ws();
    if (i < s.size() && s[i] == c) {
      ++i;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!eat(c)) fail(std::string("expected '") + c + "'");
  }
  // A coordinate or timestep: a whole int. Anything wider is an error naming the number,
  // never truncated to a smaller one that happens to be a cell.
  int number() {
    skip_ws();
    size_t b = i;
    if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i;
    if (b == i || (i == b + 1 && !std::isdigit(static_cast<unsigned char>(s[b])))) fail("expected a number");
    const size_t digits = s[b] == '+' ? b + 1 : b;  // from_chars takes no '+'
    long long v = 0;
    const auto [end, ec] = std::from_chars(s.data() + digits, s.data() + i, v);
    if (ec != std::errc() || end != s.data() + i || v < INT_MIN || v > INT_MAX) {
      const std::string text = s.substr(b, i - b);
      i = b;  // the error points at the number's first column
      fail("number " + text + " is out of range");
    }
    return static_cast<int>(v);
  }
  [[noreturn]] void fail(const std::string& what) {
    throw InputError(source, line, what + " at column " + std::to_string(i + 1));
  }
};

CellId checked_cell(const Grid& grid, int row, int col, Cursor& cur) {
  if (!grid.in_bounds(row, col))
    cur.fail("cell (row " + std::to_string(row) + ", col " + std::to_string(col) + ") is outside the map");
  return grid.id(row, col);
}

// Paths of unequal length are padded to the longest; a file listing few cells must not make
// that a huge allocation (one long path beside many short ones). Padding up to this factor of
// the cells listed, or up to kPadFloor cells in all, is accepted.
constexpr size_t kPadFactor = 64, kPadFloor = size_t{1} << 24;

void check_padding(const std::vector<std::vector<CellId>>& paths, Cursor& cur) {
  size_t listed = 0, longest = 0;
  for (const auto& p : paths) listed += p.size(), longest = std::max(longest, p.size());
  const size_t padded = longest * paths.size();  // each factor is at most the file's length: no wrap
  if (padded > std::max(kPadFactor * listed, kPadFloor))
    cur.fail(std::to_string(paths.size()) + " paths of up to " + std::to_string(longest) + " steps would pad to " +
             std::to_string(padded) + " cells, more than " + std::to_string(kPadFactor) + " times the " +
             std::to_string(listed) + " cells listed");
}

Solution parse_json_paths(const Grid& grid, const std::string& text, const std::string& source) {
  Cursor cur{text, 0, source, 1};
  std::vector<std::vector<CellId>> paths;
  cur.expect('[');
  if (!cur.eat(']')) {
    do {
      cur.expect('[');
      std::vector<CellId> path;
      if (!cur.eat(']')) {
        do {
          cur.expect('[');
          const int r = cur.number();
          cur.expect(',');
          const int c = cur.number();
          cur.expect(']');
          path.push_back(checked_cell(grid, r, c, cur));
        } while (cur.eat(','));
        cur.expect(']');
      }
      paths.push_back(std::move(path));
    } while (cur.eat(','));
    cur.expect(']');
  }
  cur.skip_ws();
  if (cur.i != text.size()) cur.fail("unexpected text after the list of paths");
  check_padding(paths, cur);
  return paths_to_solution(paths);
}

Solution parse_lacam(const Grid& grid, std::istream& in, const std::string& source) {
  std::string line;
  int lineno = 0;
  bool in_solution = false;
  Solution sol;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!in_solution) {
      if (line.rfind("solution=", 0) == 0) in_solution = true;
      continue;
    }
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    Cursor cur{line, 0, source, lineno};
    const int t = cur.number();
    if (t < 0 || static_cast<size_t>(t) != sol.size()) cur.fail("expected timestep " + std::to_string(sol.size()) + ", got " + std::to_string(t));
    cur.expect(':');
    Config config;
    while (cur.eat('(')) {
      const int x = cur.number();
      cur.expect(',');
      const int y = cur.number();
      cur.expect(')');
      config.push_back(checked_cell(grid, y, x, cur));
      cur.eat(',');
    }
    cur.skip_ws();
    if (cur.i != line.size()) cur.fail("unexpected character");
    if (!sol.empty() && config.size() != sol.front().size())
      cur.fail("timestep has " + std::to_string(config.size()) + " agents, the first has " + std::to_string(sol.front().size()));
    sol.push_back(std::move(config));
  }
  if (!in_solution) throw InputError(source, lineno, "no 'solution=' line found (lacam plan format)");
  return sol;
}

}  // namespace

Solution parse_plan(const Grid& grid, std::istream& in, const std::string& source) {
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '[') return parse_json_paths(grid, text, source);
  std::istringstream lines(text);
  return parse_lacam(grid, lines, source);
}

Solution read_plan(const Grid& grid, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file");
  return parse_plan(grid, in, path);
}

}  // namespace mapfw
