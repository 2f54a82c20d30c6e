// mapfw-bench-training: short-budget quality on the paper's training distribution, binary against binary.
// A program of its own (not a mapfw command): it runs other mapfw builds. Runs `BINARY solve --family F --seed S --agents N --solver lacam --time-limit-ms T --cpu-clock --json`
// (one thread) for every binary, family, agent count, seed and both budgets, as child processes, K at a time,
// the binaries alternating job by job so that machine noise hits all of them alike. Prints one JSON line per
// row, then a table, per binary: one row per (family, agent count), one per family over all agent counts (when
// there are several) and one over everything ("all"): Σ SoC at both budgets, the short budget's excess over
// the long one, instances within 2 %, the worst instance, and the short Σ as a ratio to the first binary's.
// Runs that fail or find no plan are listed and make the exit code 1.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "child_process.hpp"
#include "cli_main.hpp"
#include "cli_util.hpp"
#include "command_registry.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/generators.hpp"

namespace {

using mapfw::InputError;
using mapfw::app::CommandFailed;
using nlohmann::json;

struct Options {
  std::vector<std::string> binaries;  // NAME=PATH
  std::string families = "random,mazes", seeds = "0-15", agents = "32", budgets = "100,10000", raw, reuse;
  int jobs = 2;
  bool per_instance = false;
};

struct Binary {
  std::string name, path;
};

// The command line, checked: every error names the option.
struct Plan {
  std::vector<Binary> binaries;
  std::vector<std::string> families;
  std::vector<int> seeds, agents;
  int short_ms = 0, long_ms = 0;
};

int positive_int(const std::string& text) {
  const std::optional<int> v = mapfw::app::whole_int(text);
  return v && *v > 0 ? *v : -1;
}

Plan check_options(const Options& o) {
  Plan plan;
  const std::vector<std::string> specs = o.binaries.empty()
      ? std::vector<std::string>{std::string("this=") + MAPFW_BINARY}
      : o.binaries;
  std::set<std::string> names;
  for (const auto& spec : specs) {
    const auto eq = spec.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
      throw InputError("--binary", 0, "expected NAME=PATH, got '" + spec + "'");
    Binary b{spec.substr(0, eq), spec.substr(eq + 1)};
    if (!names.insert(b.name).second) throw InputError("--binary", 0, "the name '" + b.name + "' is given twice");
    if (!mapfw::app::is_executable_file(b.path))
      throw InputError("--binary", 0, b.name + "=" + b.path + ": '" + b.path + "' is not an executable file");
    plan.binaries.push_back(b);
  }
  const auto& known = mapfw::generator_families();
  for (const auto& f : mapfw::app::split_list(o.families, "--families")) {
    if (std::find(known.begin(), known.end(), f) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw InputError("--families", 0, "unknown family '" + f + "' (known: " + list + ")");
    }
    if (std::find(plan.families.begin(), plan.families.end(), f) != plan.families.end())
      throw InputError("--families", 0, "'" + f + "' is given twice");
    plan.families.push_back(f);
  }
  plan.seeds = mapfw::app::parse_int_list(o.seeds, "--seeds");
  for (size_t k = 0; k < plan.seeds.size(); ++k) {
    if (plan.seeds[k] < 0) throw InputError("--seeds", 0, "seeds are non-negative, got " + std::to_string(plan.seeds[k]));
    if (std::find(plan.seeds.begin(), plan.seeds.begin() + k, plan.seeds[k]) != plan.seeds.begin() + k)
      throw InputError("--seeds", 0, "seed " + std::to_string(plan.seeds[k]) + " is given twice");
  }
  const auto budgets = mapfw::app::split_list(o.budgets, "--budgets");
  if (budgets.size() == 2) {
    plan.short_ms = positive_int(budgets[0]);
    plan.long_ms = positive_int(budgets[1]);
  }
  if (plan.short_ms <= 0 || plan.long_ms <= plan.short_ms)
    throw InputError("--budgets", 0, "expected SHORT,LONG: two positive integers (ms) with SHORT < LONG, got '" +
                                         o.budgets + "'");
  plan.agents = mapfw::app::parse_int_list(o.agents, "--agents");
  for (size_t k = 0; k < plan.agents.size(); ++k) {
    if (plan.agents[k] <= 0)
      throw InputError("--agents", 0, "agent counts are positive, got " + std::to_string(plan.agents[k]));
    if (std::find(plan.agents.begin(), plan.agents.begin() + k, plan.agents[k]) != plan.agents.begin() + k)
      throw InputError("--agents", 0, std::to_string(plan.agents[k]) + " agents is given twice");
  }
  return plan;
}

// One instance of the distribution; each is solved by every binary at both budgets.
struct Instance {
  std::string family;
  int agents, seed;
};

struct Job {
  size_t binary;
  Instance instance;
  int budget_ms;
};
using RunKey = std::tuple<std::string, std::string, int, int, int>;  // binary name, family, agents, seed, budget

RunKey key_of(const std::string& binary, const Instance& i, int budget_ms) {
  return {binary, i.family, i.agents, i.seed, budget_ms};
}

// One solver run as the report sees it.
struct Run {
  enum Status { Solved, Unsolved, Failed } status = Failed;
  long soc = 0;
  std::string problem;  // why it is not Solved
  json raw;             // the --raw line
};

const char* status_name(Run::Status s) { return s == Run::Solved ? "solved" : s == Run::Unsolved ? "unsolved" : "failed"; }

std::string last_line(const std::string& text) {
  std::istringstream in(text);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

// `mapfw solve --json` prints one object and exits 0 with a plan, 1 without one; anything else is a failure.
Run classify(const mapfw::app::ChildResult& child) {
  Run run;
  const std::string err = last_line(child.err);
  json result = json::parse(last_line(child.out), nullptr, false);
  const bool has_json = result.is_object() && result.contains("solved") && result["solved"].is_boolean();
  if (child.timed_out) {
    run.problem = "killed after " + std::to_string(static_cast<long>(child.wall_ms / 1000)) + " s (wall clock)";
  } else if (!has_json) {
    run.problem = "exit " + std::to_string(child.exit_code) + ", no JSON result" + (err.empty() ? "" : ": " + err);
  } else if (result["solved"].get<bool>()) {
    if (child.exit_code == 0 && result.contains("soc") && result["soc"].is_number_integer() && result["soc"] > 0) {
      run.status = Run::Solved;
      run.soc = result["soc"].get<long>();
    } else {
      run.problem = "exit " + std::to_string(child.exit_code) + " with solved=true and soc " +
                    (result.contains("soc") ? result["soc"].dump() : "missing");
    }
  } else if (child.exit_code == 1) {
    run.status = Run::Unsolved;
    run.problem = err.empty() ? "no solution" : err;
  } else {
    run.problem = "exit " + std::to_string(child.exit_code) + " with solved=false" + (err.empty() ? "" : ": " + err);
  }
  run.raw = json{{"status", status_name(run.status)}, {"exit_code", child.exit_code}, {"wall_ms", child.wall_ms},
                 {"result", has_json ? result : json(nullptr)}};
  if (!run.problem.empty()) run.raw["problem"] = run.problem;
  return run;
}

// The agent count of a --raw line: its own "agents" field (every line written since agent lists exist has it),
// else the solve result's, else the command line's single --agents value.
int agents_of_raw_line(const json& j, const std::vector<int>& agents, const std::string& path, int line) {
  if (j.contains("agents")) return j["agents"].get<int>();
  if (j.contains("result") && j["result"].is_object() && j["result"].contains("agents"))
    return j["result"]["agents"].get<int>();
  if (agents.size() == 1) return agents.front();
  throw InputError(path, line, "the line has no \"agents\" field and --agents names " + std::to_string(agents.size()) +
                                   " counts: cannot tell which run it is (reuse it with a single --agents value)");
}

// Runs of an earlier --raw file (same binary names) instead of running them again.
std::map<RunKey, Run> read_reuse(const std::string& path, const std::vector<int>& agents) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open --reuse file");
  std::map<RunKey, Run> runs;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    const json j = json::parse(text, nullptr, false);
    if (!j.is_object()) throw InputError(path, line, "expected a --raw line (a JSON object), got '" + text.substr(0, 60) + "'");
    const int n = agents_of_raw_line(j, agents, path, line);
    try {
      Run run;
      run.raw = j;
      const json& result = j.at("result");
      const std::string status = j.contains("status") ? j["status"].get<std::string>()
                                 : result.is_object() && result.value("solved", false) ? "solved"
                                                                                       : "unsolved";
      if (status == "solved") {
        run.status = Run::Solved;
        run.soc = result.at("soc").get<long>();
      } else {
        run.status = status == "unsolved" ? Run::Unsolved : Run::Failed;
        run.problem = j.value("problem", status) + " (reused)";
      }
      run.raw["agents"] = n;
      runs[{j.at("binary").get<std::string>(), j.at("family").get<std::string>(), n, j.at("seed").get<int>(),
            j.at("budget_ms").get<int>()}] = run;
    } catch (const std::exception& e) {
      throw InputError(path, line, std::string("expected a --raw line {binary, family, seed, agents, budget_ms, result}: ") +
                                       e.what());
    }
  }
  return runs;
}

std::string thousands(long v) {
  std::string digits = std::to_string(std::labs(v)), out;
  for (size_t k = 0; k < digits.size(); ++k) {
    if (k > 0 && (digits.size() - k) % 3 == 0) out += ',';
    out += digits[k];
  }
  return (v < 0 ? "-" : "") + out;
}

std::string fixed(double v, int decimals, bool sign = false) {
  char buf[64];
  std::snprintf(buf, sizeof buf, sign ? "%+.*f" : "%.*f", decimals, v);
  return buf;
}

std::string duration_text(double seconds) {
  const long s = std::lround(seconds);
  return s >= 60 ? std::to_string(s / 60) + " min " + std::to_string(s % 60) + " s" : std::to_string(s) + " s";
}

// Runs every job not yet in `runs`, `jobs` children at a time; progress on stderr, --raw lines as they end.
void run_jobs(const Plan& plan, const Options& o, const std::vector<Job>& todo, std::map<RunKey, Run>& runs,
              std::ofstream* raw) {
  // Jobs take about their budget (CPU clock) plus start-up: the ETA weighs them so.
  auto weight = [](const Job& j) { return j.budget_ms + 50.0; };
  double total_weight = 0, done_weight = 0;
  for (const auto& j : todo) total_weight += weight(j);
  std::atomic<size_t> next{0};
  std::mutex mutex;
  size_t done = 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&] {
    for (size_t k; (k = next++) < todo.size();) {
      const Job& job = todo[k];
      const Binary& bin = plan.binaries[job.binary];
      const Instance& in = job.instance;
      const std::vector<std::string> argv = {bin.path, "solve", "--family", in.family, "--seed", std::to_string(in.seed),
                                             "--agents", std::to_string(in.agents), "--solver", "lacam",
                                             "--time-limit-ms", std::to_string(job.budget_ms), "--cpu-clock", "--json"};
      Run run;
      try {
        // Generous: a CPU-clock budget takes longer on a loaded machine; this only catches a hung child.
        run = classify(mapfw::app::run_child(argv, 120 + 30 * job.budget_ms / 1000.0));
      } catch (const std::exception& e) {
        run.problem = e.what();
        run.raw = json{{"status", "failed"}, {"problem", run.problem}, {"result", nullptr}};
      }
      run.raw["binary"] = bin.name;
      run.raw["family"] = in.family;
      run.raw["seed"] = in.seed;
      run.raw["agents"] = in.agents;
      run.raw["budget_ms"] = job.budget_ms;
      const std::lock_guard<std::mutex> lock(mutex);
      ++done;
      done_weight += weight(job);
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::fprintf(stderr, "[%zu/%zu] %s %s %d agents seed %d, %d ms: %s; ETA %s\n", done, todo.size(),
                   bin.name.c_str(), in.family.c_str(), in.agents, in.seed, job.budget_ms,
                   run.status == Run::Solved ? ("SoC " + std::to_string(run.soc)).c_str()
                                             : (std::string(status_name(run.status)) + ": " + run.problem).c_str(),
                   duration_text(elapsed * (total_weight - done_weight) / done_weight).c_str());
      if (raw) *raw << run.raw.dump() << std::endl;
      runs[key_of(bin.name, in, job.budget_ms)] = std::move(run);
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < std::min<int>(o.jobs, static_cast<int>(todo.size())); ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
}

// One row of the report: a set of instances as one binary solved them.
struct Row {
  enum Kind { Cell, Family, All } kind = Cell;
  std::string binary, family;  // family "all" for the All row
  std::vector<int> agents;     // one count for a Cell row, every count for the aggregates
  int instances = 0, solved_short = 0, solved_long = 0, solved_both = 0, within = 0;
  long soc_short = 0, soc_long = 0;  // over the instances solved at both budgets
  std::optional<Instance> worst;     // the instance with the largest excess
  double worst_excess = 0;
  std::optional<double> vs_baseline;  // Σ short / the first binary's, over instances both solved at both budgets
};

const char* kind_name(Row::Kind k) { return k == Row::Cell ? "cell" : k == Row::Family ? "family" : "all"; }

// Every row is summed straight from the runs of its instances (not from other rows), so the table and the
// JSON lines of the aggregates can be checked against the cells.
Row summarize(const Plan& plan, const std::map<RunKey, Run>& runs, const std::string& binary,
              const std::vector<Instance>& instances) {
  const int S = plan.short_ms, L = plan.long_ms;
  const std::string& base = plan.binaries.front().name;
  auto run = [&](const std::string& b, const Instance& i, int t) -> const Run& { return runs.at(key_of(b, i, t)); };
  auto solved = [&](const std::string& b, const Instance& i, int t) { return run(b, i, t).status == Run::Solved; };
  auto solved_both = [&](const std::string& b, const Instance& i) { return solved(b, i, S) && solved(b, i, L); };
  Row row;
  row.binary = binary;
  long mine = 0, theirs = 0;
  for (const Instance& i : instances) {
    ++row.instances;
    row.solved_short += solved(binary, i, S);
    row.solved_long += solved(binary, i, L);
    if (!solved_both(binary, i)) continue;
    ++row.solved_both;
    const long a = run(binary, i, S).soc, b = run(binary, i, L).soc;
    row.soc_short += a;
    row.soc_long += b;
    const double excess = static_cast<double>(a) / b - 1;
    row.within += excess <= 0.02;
    if (!row.worst || excess > row.worst_excess) {
      row.worst_excess = excess;
      row.worst = i;
    }
    if (solved_both(base, i)) {
      mine += a;
      theirs += run(base, i, S).soc;
    }
  }
  if (theirs > 0) row.vs_baseline = static_cast<double>(mine) / theirs;
  return row;
}

// Per binary: a Cell row per (family, agents), a Family row per family when there are several agent counts
// (with one count it would repeat the cell), and the All row.
std::vector<Row> build_rows(const Plan& plan, const std::map<RunKey, Run>& runs) {
  std::vector<Row> rows;
  for (const auto& bin : plan.binaries) {
    std::vector<Instance> everything;
    for (const auto& f : plan.families) {
      std::vector<Instance> family;
      for (int n : plan.agents) {
        std::vector<Instance> cell;
        for (int seed : plan.seeds) cell.push_back({f, n, seed});
        Row row = summarize(plan, runs, bin.name, cell);
        row.family = f;
        row.agents = {n};
        rows.push_back(row);
        family.insert(family.end(), cell.begin(), cell.end());
      }
      if (plan.agents.size() > 1) {
        Row row = summarize(plan, runs, bin.name, family);
        row.kind = Row::Family;
        row.family = f;
        row.agents = plan.agents;
        rows.push_back(row);
      }
      everything.insert(everything.end(), family.begin(), family.end());
    }
    Row row = summarize(plan, runs, bin.name, everything);
    row.kind = Row::All;
    row.family = "all";
    row.agents = plan.agents;
    rows.push_back(row);
  }
  return rows;
}

std::string join(const std::vector<int>& values) {
  std::string out;
  for (int v : values) out += (out.empty() ? "" : ",") + std::to_string(v);
  return out;
}

json row_json(const Plan& plan, const Row& r) {
  const bool has_worst = r.worst.has_value();
  return json{{"binary", r.binary},
              {"row", kind_name(r.kind)},
              {"family", r.family},
              {"agents", r.kind == Row::Cell ? json(r.agents.front()) : json(r.agents)},
              {"seeds", plan.seeds},
              {"short_ms", plan.short_ms},
              {"long_ms", plan.long_ms},
              {"clock", "cpu"},
              {"instances", r.instances},
              {"solved_short", r.solved_short},
              {"solved_long", r.solved_long},
              {"solved_both", r.solved_both},
              {"soc_short", r.soc_short},
              {"soc_long", r.soc_long},
              {"excess_pct", r.soc_long > 0 ? json(100.0 * r.soc_short / r.soc_long - 100) : json(nullptr)},
              {"within_2pct", r.within},
              {"worst_excess_pct", has_worst ? json(100 * r.worst_excess) : json(nullptr)},
              {"worst_family", has_worst ? json(r.worst->family) : json(nullptr)},
              {"worst_agents", has_worst ? json(r.worst->agents) : json(nullptr)},
              {"worst_seed", has_worst ? json(r.worst->seed) : json(nullptr)},
              {"short_vs_baseline", r.vs_baseline ? json(*r.vs_baseline) : json(nullptr)}};
}

// "+4.2 % (seed 7)", naming the family and agent count too where the row spans several.
std::string worst_text(const Row& r) {
  if (!r.worst) return "-";
  std::string where = r.kind == Row::All ? r.worst->family + ", " : "";
  if (r.agents.size() > 1) where += std::to_string(r.worst->agents) + " agents, ";
  return fixed(100 * r.worst_excess, 1, true) + " % (" + where + "seed " + std::to_string(r.worst->seed) + ")";
}

void report(const Plan& plan, const Options& o, const std::map<RunKey, Run>& runs) {
  const int S = plan.short_ms, L = plan.long_ms;
  const std::vector<Row> rows = build_rows(plan, runs);
  for (const auto& r : rows) std::cout << row_json(plan, r).dump() << "\n";

  const std::string s_label = std::to_string(S) + " ms", l_label = std::to_string(L) + " ms";
  std::cout << "\n" << join(plan.agents) << " agents, seeds " << o.seeds << ", SoC after " << s_label << " vs " << l_label
            << " (--cpu-clock, one thread, " << o.jobs << " processes at a time); baseline: "
            << plan.binaries.front().name << "\n"
            << "| binary | family | agents | solved | Σ SoC " << s_label << " | Σ SoC " << l_label
            << " | excess | within 2 % | worst | Σ " << s_label << " / baseline |\n"
            << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    std::cout << "| " << r.binary << " | " << r.family << " | " << join(r.agents) << " | " << r.solved_both << "/"
              << r.instances << " | " << thousands(r.soc_short) << " | " << thousands(r.soc_long) << " | "
              << (r.soc_long > 0 ? fixed(100.0 * r.soc_short / r.soc_long - 100, 2, true) + " %" : "-") << " | "
              << r.within << "/" << r.instances << " | " << worst_text(r) << " | "
              << (r.vs_baseline ? fixed(*r.vs_baseline, 4) : "-") << " |\n";
  }

  auto solved_both = [&](const std::string& b, const Instance& i) {
    return runs.at(key_of(b, i, S)).status == Run::Solved && runs.at(key_of(b, i, L)).status == Run::Solved;
  };
  if (o.per_instance) {
    std::cout << "\n| binary | family | agents | seed | SoC " << s_label << " | SoC " << l_label << " | excess |\n"
              << "|---|---|---|---|---|---|---|\n";
    auto cell = [&](const Run& run) { return run.status == Run::Solved ? std::to_string(run.soc) : status_name(run.status); };
    for (const auto& bin : plan.binaries)
      for (const auto& f : plan.families)
        for (int n : plan.agents)
          for (int seed : plan.seeds) {
            const Instance i{f, n, seed};
            const Run &a = runs.at(key_of(bin.name, i, S)), &b = runs.at(key_of(bin.name, i, L));
            std::cout << "| " << bin.name << " | " << f << " | " << n << " | " << seed << " | " << cell(a) << " | "
                      << cell(b) << " | "
                      << (solved_both(bin.name, i) ? fixed(100.0 * a.soc / b.soc - 100, 1, true) + " %" : "-") << " |\n";
          }
  }

  int bad = 0;
  for (const auto& [key, run] : runs) {
    if (run.status == Run::Solved) continue;
    const auto& [b, f, n, seed, t] = key;
    if (bad++ == 0) std::cout << "\n";
    std::cout << (run.status == Run::Unsolved ? "not solved: " : "failed: ") << b << " " << f << " " << n
              << " agents seed " << seed << " at " << t << " ms: " << run.problem << "\n";
  }
  std::cout.flush();
  if (bad > 0)
    throw CommandFailed(std::to_string(bad) + " of " + std::to_string(runs.size()) +
                        " runs failed or found no plan (listed above)");
}

void run(const Options& o) {
  const Plan plan = check_options(o);
  std::unique_ptr<std::ofstream> raw;
  if (!o.raw.empty()) {
    raw = std::make_unique<std::ofstream>(o.raw);
    if (!*raw) throw InputError("--raw", 0, "cannot write " + o.raw);
  }
  // Only the runs this command line asks for count; a --reuse file may hold more.
  std::map<RunKey, Run> runs;
  if (!o.reuse.empty()) {
    for (auto& [key, run] : read_reuse(o.reuse, plan.agents)) {
      const auto& [b, f, n, seed, t] = key;
      const auto& binary_name = b;  // clang 14 cannot capture a structured binding in a lambda
      const bool wanted =
          std::any_of(plan.binaries.begin(), plan.binaries.end(),
                      [&](const Binary& x) { return x.name == binary_name; }) &&
          std::find(plan.families.begin(), plan.families.end(), f) != plan.families.end() &&
          std::find(plan.agents.begin(), plan.agents.end(), n) != plan.agents.end() &&
          std::find(plan.seeds.begin(), plan.seeds.end(), seed) != plan.seeds.end() &&
          (t == plan.short_ms || t == plan.long_ms);
      if (!wanted) continue;
      if (raw) *raw << run.raw.dump() << "\n";
      runs.emplace(key, std::move(run));
    }
  }
  // Long runs first (they dominate the wall time, and the ETA is then pessimistic, not optimistic);
  // the binaries alternate job by job.
  std::vector<Job> todo;
  for (int t : {plan.long_ms, plan.short_ms})
    for (const auto& f : plan.families)
      for (int n : plan.agents)
        for (int seed : plan.seeds)
          for (size_t b = 0; b < plan.binaries.size(); ++b)
            if (!runs.count(key_of(plan.binaries[b].name, {f, n, seed}, t))) todo.push_back({b, {f, n, seed}, t});
  std::fprintf(stderr,
               "bench training: %zu runs (%zu binaries x %zu families x %zu agent counts x %zu seeds x 2 budgets%s), "
               "%d at a time\n",
               todo.size(), plan.binaries.size(), plan.families.size(), plan.agents.size(), plan.seeds.size(),
               runs.empty() ? "" : (", " + std::to_string(runs.size()) + " reused from " + o.reuse).c_str(), o.jobs);
  run_jobs(plan, o, todo, runs, raw.get());
  report(plan, o, runs);
}

void add_options(CLI::App& cmd, Options& o) {
  cmd.add_option("--binary", o.binaries,
                 "NAME=PATH of a mapfw binary to run, repeatable (the first is the baseline); default: this build's mapfw");
  cmd.add_option("--families", o.families, "comma list of map families")->capture_default_str();
  cmd.add_option("--seeds", o.seeds, "seeds (map, instance and solver), e.g. 0-15 or 0,3,7")->capture_default_str();
  cmd.add_option("--agents", o.agents, "agents per instance: one count or a list, e.g. 16,24,32")->capture_default_str();
  cmd.add_option("--budgets", o.budgets, "SHORT,LONG budgets in ms of CPU time")->capture_default_str();
  cmd.add_option("--jobs", o.jobs, "solver processes at a time (one thread each)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd.add_option("--raw", o.raw, "write one JSON line per run (binary, family, agents, seed, budget_ms, result) here");
  cmd.add_option("--reuse", o.reuse, "take the runs found in this --raw file (same binary names; runs of other agent counts, seeds, budgets are left out) instead of running them")
      ->check(CLI::ExistingFile);
  cmd.add_flag("--per-instance", o.per_instance, "also print every instance's SoC at both budgets");
}

}  // namespace

// Exit codes as mapfw's (run_cli): 2 for a bad command line, 1 for a failed or unsolved run.
int main(int argc, char** argv) {
  CLI::App cmd{
      "Short-budget SoC on the training distribution: `mapfw solve` children at two budgets, "
      "JSON line per row (binary x family x agents, family totals, all), then a table; exit 1 if a run fails or finds no plan",
      "mapfw-bench-training"};
  Options o;
  add_options(cmd, o);
  return mapfw::app::run_cli(cmd, argc, argv, "mapfw-bench-training", [&] { run(o); });
}
