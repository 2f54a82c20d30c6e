// mapfw bench solve: run a list of solver benchmarks, one JSON line per row and a table.
// List file: one row per line, `#` starts a comment, fields separated by spaces:
//   MAP SCEN AGENTS TIME_LIMIT_MS THREADS [SOLVER] [SEED]
// SCEN "-" samples the instance by SEED; relative paths are read from the list's folder. Every line is
// checked (fields whole, files present) before the first row runs; a bad one is an InputError naming the
// list file and line (exit 2).
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "cli_util.hpp"
#include "solve_common.hpp"

namespace {

struct Row {
  std::string map, scen, solver;
  int agents = 0, threads = 1;
  double time_limit_ms = 0;
  uint64_t seed = 0;
  int line = 0;
};

// List fields are read whole ("10x" is an error, not 10): a bad field throws an InputError naming the list
// file, the line and the field.
struct FieldReader {
  const std::string& path;
  int line;

  [[noreturn]] void fail(const std::string& field, const std::string& expected, const std::string& text) const {
    throw mapfw::InputError(path, line, field + ": expected " + expected + ", got '" + text + "'");
  }
  int positive_int(const std::string& text, const std::string& field) const {
    const std::optional<int> v = mapfw::app::whole_int(text);
    if (!v || *v <= 0) fail(field, "a positive integer", text);
    return *v;
  }
  double positive_number(const std::string& text, const std::string& field) const {
    const std::optional<double> v = mapfw::app::whole_double(text);
    if (!v || !(*v > 0) || !std::isfinite(*v)) fail(field, "a positive number", text);
    return *v;
  }
  uint64_t seed(const std::string& text) const {
    // A digit first: std::stoull would read "-1" as 2^64 - 1.
    const std::optional<uint64_t> v =
        !text.empty() && std::isdigit(static_cast<unsigned char>(text[0])) ? mapfw::app::whole_uint64(text) : std::nullopt;
    if (!v) fail("SEED", "a non-negative integer", text);
    return *v;
  }
};

constexpr const char* kLineFormat = "MAP SCEN AGENTS TIME_LIMIT_MS THREADS [SOLVER] [SEED]";

std::vector<Row> read_rows(const std::string& path, const std::string& default_solver) {
  std::ifstream in(path);
  if (!in) throw mapfw::InputError(path, 0, "cannot open list file");
  const std::filesystem::path base = std::filesystem::path(path).parent_path();
  auto resolve = [&](const std::string& p) {
    return p == "-" || std::filesystem::path(p).is_absolute() ? p : (base / p).string();
  };
  std::vector<Row> rows;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    if (const auto hash = text.find('#'); hash != std::string::npos) text.resize(hash);
    std::istringstream words(text);
    std::vector<std::string> f;
    for (std::string w; words >> w;) f.push_back(w);
    if (f.empty()) continue;  // blank or comment
    if (f.size() < 5 || f.size() > 7)
      throw mapfw::InputError(path, line, "expected " + std::string(kLineFormat) + ", got " + std::to_string(f.size()) +
                                              " field(s)");
    Row row;
    row.line = line;
    row.map = resolve(f[0]);
    row.scen = f[1] == "-" ? "" : resolve(f[1]);
    const FieldReader read{path, line};
    row.agents = read.positive_int(f[2], "AGENTS");
    row.time_limit_ms = read.positive_number(f[3], "TIME_LIMIT_MS");
    row.threads = read.positive_int(f[4], "THREADS");
    row.solver = f.size() > 5 ? f[5] : default_solver;
    if (row.solver != "lacam" && row.solver != "pibt") read.fail("SOLVER", "lacam or pibt", row.solver);
    if (f.size() > 6) row.seed = read.seed(f[6]);
    for (const std::string* file : {&row.map, &row.scen})
      if (!file->empty() && !std::filesystem::is_regular_file(*file))
        throw mapfw::InputError(path, line, (file == &row.map ? "MAP" : "SCEN") + std::string(": no such file '") + *file + "'");
    rows.push_back(row);
  }
  if (rows.empty()) throw mapfw::InputError(path, 0, "no benchmark rows");
  return rows;
}

void run(const std::string& list, const std::string& default_solver, bool cpu_clock, bool stats) {
  using namespace mapfw;
  const auto rows = read_rows(list, default_solver);
  struct Line {
    std::string name;
    solvers::SolveResult r;
    double wall_ms;
  };
  std::vector<Line> done;
  for (size_t k = 0; k < rows.size(); ++k) {
    const Row& row = rows[k];
    std::cerr << "[" << k + 1 << "/" << rows.size() << "] " << row.solver << " " << row.map << " N=" << row.agents
              << " " << row.time_limit_ms << " ms x" << row.threads << "\n";
    app::ProblemSource src;
    src.map = row.map;
    src.scen = row.scen;
    src.agents = row.agents;
    src.seed = row.seed;
    // The map or scenario file itself may be bad (e.g. fewer agents than asked): say which list line names it.
    app::Problem p;
    try {
      p = app::load_problem(src);
    } catch (const InputError& e) {
      throw InputError(list, row.line, e.what());
    }
    solvers::SolveOptions opt;
    opt.time_limit_ms = row.time_limit_ms;
    opt.threads = row.threads;
    opt.seed = row.seed;
    opt.cpu_clock = cpu_clock;
    const auto t0 = std::chrono::steady_clock::now();
    solvers::SolveResult r = solvers::solve(row.solver, p.map.grid, p.inst, opt);
    const double wall = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json j = app::result_json(r);
    j["map"] = row.map;
    j["scen"] = row.scen.empty() ? "-" : row.scen;
    j["agents"] = row.agents;
    j["solver"] = row.solver;
    j["threads"] = row.threads;
    j["time_limit_ms"] = row.time_limit_ms;
    j["seed"] = row.seed;
    j["wall_ms"] = wall;
    j["clock"] = cpu_clock ? "cpu" : "wall";
    if (stats) j["stats"] = app::stats_json(r.stats);
    std::cout << j.dump() << std::endl;
    done.push_back({std::filesystem::path(row.map).stem().string(), std::move(r), wall});
  }
  // The table: quality as a ratio to the lower bound measured in the same row.
  std::printf("\n%-26s %6s %4s %8s %10s %10s %10s %7s %9s %9s\n", "map", "N", "thr", "limit_ms", "t_first_ms", "soc",
              "soc_lb", "soc/lb", "makespan", "wall_ms");
  for (size_t k = 0; k < done.size(); ++k) {
    const auto& [name, r, wall] = done[k];
    const Row& row = rows[k];
    if (r.solved()) {
      std::printf("%-26s %6d %4d %8.0f %10.1f %10ld %10ld %7.3f %9d %9.0f\n", name.c_str(), row.agents, row.threads,
                  row.time_limit_ms, r.time_first_ms, r.cost.soc, r.soc_lb,
                  static_cast<double>(r.cost.soc) / std::max(1L, r.soc_lb), r.cost.makespan, wall);
    } else {
      std::printf("%-26s %6d %4d %8.0f %10s %10s %10ld %7s %9s %9.0f\n", name.c_str(), row.agents, row.threads,
                  row.time_limit_ms, r.status.c_str(), "-", r.soc_lb, "-", "-", wall);
    }
  }
}

const bool registered = mapfw::app::register_command({"bench-solve", [](CLI::App& root) {
  CLI::App* bench = &mapfw::app::command_group(root, "bench", "Benchmarks (`mapfw bench <what> --help`)");
  auto list = std::make_shared<std::string>();
  auto solver = std::make_shared<std::string>("lacam");
  auto* cmd = bench->add_subcommand("solve", "Run a list of solver benchmarks: JSON line per row, then a table");
  cmd->add_option("--list", *list, "list file: MAP SCEN AGENTS TIME_LIMIT_MS THREADS [SOLVER] [SEED] per line")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--solver", *solver, "solver for rows that name none")->check(CLI::IsMember({"lacam", "pibt"}));
  auto cpu_clock = std::make_shared<bool>(false);
  cmd->add_flag("--cpu-clock", *cpu_clock, "budgets and times in process CPU time / threads (shared machines)");
  auto stats = std::make_shared<bool>(false);
  cmd->add_flag("--stats", *stats, "LaCAM*: each JSON line also holds the search statistics (\"stats\", as mapfw solve --json --stats)");
  cmd->callback([list, solver, cpu_clock, stats] { run(*list, *solver, *cpu_clock, *stats); });
}, 90});

}  // namespace
