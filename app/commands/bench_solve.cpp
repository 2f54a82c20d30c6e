// mapfw bench solve: run a list of solver benchmarks, one JSON line per row and a table.
// List file: one row per line, `#` starts a comment, fields separated by spaces:
//   MAP SCEN AGENTS TIME_LIMIT_MS THREADS [SOLVER] [SEED]
// SCEN "-" samples the instance by SEED; relative paths are read from the list's folder.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "solve_common.hpp"

namespace {

struct Row {
  std::string map, scen, solver;
  int agents = 0, threads = 1;
  double time_limit_ms = 0;
  uint64_t seed = 0;
  int line = 0;
};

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
    std::istringstream fields(text);
    Row row;
    row.line = line;
    if (!(fields >> row.map)) continue;  // blank or comment
    if (!(fields >> row.scen >> row.agents >> row.time_limit_ms >> row.threads)) {
      throw mapfw::InputError(path, line, "expected MAP SCEN AGENTS TIME_LIMIT_MS THREADS [SOLVER] [SEED]");
    }
    if (!(fields >> row.solver)) row.solver = default_solver;
    fields >> row.seed;
    row.map = resolve(row.map);
    row.scen = row.scen == "-" ? "" : resolve(row.scen);
    rows.push_back(row);
  }
  if (rows.empty()) throw mapfw::InputError(path, 0, "no benchmark rows");
  return rows;
}

void run(const std::string& list, const std::string& default_solver, bool cpu_clock) {
  using namespace mapfw;
  const auto rows = read_rows(list, default_solver);
  struct Line {
    std::string name;
    SolveResult r;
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
    const app::Problem p = app::load_problem(src);
    SolveOptions opt;
    opt.time_limit_ms = row.time_limit_ms;
    opt.threads = row.threads;
    opt.seed = row.seed;
    opt.cpu_clock = cpu_clock;
    const auto t0 = std::chrono::steady_clock::now();
    SolveResult r = solve(row.solver, p.map.grid, p.inst, opt);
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
  // `bench` is a group other layers may add to as well: reuse it if it exists.
  CLI::App* bench = nullptr;
  for (CLI::App* sub : root.get_subcommands([](CLI::App* a) { return a->get_name() == "bench"; })) bench = sub;
  if (bench == nullptr) {
    bench = root.add_subcommand("bench", "Benchmarks (`mapfw bench <what> --help`)");
    bench->require_subcommand(1);
  }
  auto list = std::make_shared<std::string>();
  auto solver = std::make_shared<std::string>("lacam");
  auto* cmd = bench->add_subcommand("solve", "Run a list of solver benchmarks: JSON line per row, then a table");
  cmd->add_option("--list", *list, "list file: MAP SCEN AGENTS TIME_LIMIT_MS THREADS [SOLVER] [SEED] per line")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--solver", *solver, "solver for rows that name none")->check(CLI::IsMember({"lacam", "pibt"}));
  auto cpu_clock = std::make_shared<bool>(false);
  cmd->add_flag("--cpu-clock", *cpu_clock, "budgets and times in process CPU time / threads (shared machines)");
  cmd->callback([list, solver, cpu_clock] { run(*list, *solver, *cpu_clock); });
}, 90});

}  // namespace
