// The trainer's throughput benchmark: settings alternating round by round in one process,
// process CPU time and wall time around the timed optimizer steps only.
#include "mapfw/train/bench.hpp"

#include <time.h>

#include <torch/csrc/autograd/profiler_legacy.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iomanip>
#include <map>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "mapfw/core/comma_list.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/train/options.hpp"
#include "mapfw/train/shard_source.hpp"
#include "mapfw/train/stream_source.hpp"

namespace mapfw::train {

namespace {

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::vector<std::string> split_words(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> words;
  std::string w;
  while (in >> w) words.push_back(w);
  return words;
}

std::string join_words(const std::vector<std::string>& words) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : " ") + w;
  return s;
}

// The bench's base configuration: the `models/tiny` command, without files or validation.
TrainConfig base_config(const std::string& model) {
  TrainConfig c;
  c.model_size = model;
  c.out_dir = "(bench)";  // validate() wants one; cleared again in setting_config
  c.micro_batch = 32;
  c.accumulation = 1;
  c.lr = 1e-3;
  c.min_lr = 1e-4;
  c.warmup_steps = 50;
  c.dropout = 0;
  c.threads = 1;
  c.device = "cpu";
  c.precision = "fp32";
  c.seed = 1337;
  c.max_steps = 1000000;
  return c;
}

TrainConfig setting_config(const std::string& model, const BenchSetting& setting) {
  TrainConfig c = base_config(model);
  try {
    parse_train_args(setting.args, c);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("setting '" + setting.name + "': " + e.what());
  }
  if (c.device != "cpu") throw std::invalid_argument("setting '" + setting.name + "': the bench runs on the CPU");
  c.out_dir.clear();  // no log, metrics or checkpoint files
  return c;
}

std::string fixed(double v, int precision) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << v;
  return s.str();
}

// Self CPU time per operator (its time minus that of the operators it called) over the
// events of libtorch's legacy profiler: where a step's time goes, by operator.
std::vector<std::pair<std::string, double>> self_times(
    const torch::autograd::profiler::thread_event_lists& lists) {
  using torch::autograd::profiler::EventKind;
  using torch::autograd::profiler::LegacyEvent;
  std::map<std::string, double> self;
  for (const auto& events : lists) {
    struct Open {
      const LegacyEvent* start;
      double children_us;
    };
    std::vector<Open> stack;
    for (const auto& e : events) {
      if (e.kind() == EventKind::PushRange) {
        stack.push_back({&e, 0.0});
      } else if (e.kind() == EventKind::PopRange && !stack.empty()) {
        const Open open = stack.back();
        stack.pop_back();
        const double total = open.start->cpuElapsedUs(e);
        self[open.start->name()] += total - open.children_us;
        if (!stack.empty()) stack.back().children_us += total;
      }
    }
  }
  std::vector<std::pair<std::string, double>> sorted(self.begin(), self.end());
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  return sorted;
}

void print_profile(Trainer& trainer, int steps, const std::string& label, std::ostream& out) {
  namespace prof = torch::autograd::profiler;
  prof::enableProfilerLegacy(torch::profiler::impl::ProfilerConfig(torch::profiler::impl::ProfilerState::CPU));
  for (int i = 0; i < steps; ++i) trainer.step();
  const auto sorted = self_times(prof::disableProfilerLegacy());
  double total = 0;
  for (const auto& [name, us] : sorted) total += us;
  out << "profile " << label << ": self CPU time by operator over " << steps << " steps (" << fixed(total / 1e3, 1)
      << " ms)\n";
  for (size_t i = 0; i < sorted.size() && i < 25; ++i) {
    char line[256];
    std::snprintf(line, sizeof line, "  %5.1f%%  %9.1f ms  %s\n", 100 * sorted[i].second / std::max(1e-9, total),
                  sorted[i].second / 1e3, sorted[i].first.c_str());
    out << line;
  }
}

}  // namespace

BenchSetting bench_old_setting() {
  return {"old", {"--micro-batch", "32", "--accumulation", "1", "--precision", "fp32", "--threads", "1"}};
}

BenchSetting bench_new_setting() {
  return {"new", {"--micro-batch", "32", "--accumulation", "1", "--precision", "bf16", "--threads", "1"}};
}

BenchSetting parse_bench_setting(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos || colon == 0) {
    throw std::invalid_argument("--setting '" + text + "': expected NAME:OPTIONS, e.g. 'b64:--micro-batch 64'");
  }
  BenchSetting s{text.substr(0, colon), split_words(text.substr(colon + 1))};
  setting_config("tiny", s);  // refuses unknown options now rather than after minutes of timing
  return s;
}

std::vector<TrainBenchRow> run_train_bench(const TrainBenchOptions& options, const std::vector<Row>& rows,
                                           std::ostream& out) {
  if (rows.empty()) throw std::invalid_argument("the bench needs rows");
  if (options.rounds <= 0) throw std::invalid_argument("--rounds must be positive");
  const auto settings = options.settings.empty() ? std::vector<BenchSetting>{bench_old_setting(), bench_new_setting()}
                                                 : options.settings;
  for (const auto& model : options.models) {
    for (const auto& s : settings) setting_config(model, s);  // every setting checked before any timing
  }
  std::vector<TrainBenchRow> results;
  for (const auto& model : options.models) {
    const int64_t target = options.samples > 0 ? options.samples : (model == "tiny" ? 2048 : 256);
    std::vector<TrainBenchRow> table;
    for (const auto& s : settings) {
      TrainBenchRow row;
      row.model = model;
      row.setting = s.name;
      table.push_back(row);
    }
    for (int round = 0; round < options.rounds; ++round) {
      for (size_t k = 0; k < settings.size(); ++k) {
        const TrainConfig config = setting_config(model, settings[k]);
        Trainer trainer(config, std::make_unique<MemoryRowSource>(rows, "bench rows"), nullptr, nullptr);
        trainer.step();  // first-touch allocations and oneDNN's kernel generation, not timed
        const PhaseSeconds before = trainer.phase_seconds();
        const double cpu0 = process_cpu_seconds(), wall0 = wall_seconds();
        int64_t samples = 0;
        while (samples < target) {
          trainer.step();
          samples += config.effective_batch();
        }
        const double cpu = process_cpu_seconds() - cpu0, wall = wall_seconds() - wall0;
        PhaseSeconds phases = trainer.phase_seconds();
        phases.data -= before.data;
        phases.forward -= before.forward;
        phases.backward -= before.backward;
        phases.optimizer -= before.optimizer;
        auto& row = table[k];
        row.samples += samples;
        row.cpu_seconds += cpu;
        row.wall_seconds += wall;
        row.phases += phases;
        out << "bench train: " << model << " " << settings[k].name << " round " << round + 1 << "/" << options.rounds
            << ": " << samples << " samples, " << fixed(samples / std::max(1e-12, cpu), 1) << " per CPU-s, "
            << fixed(samples / std::max(1e-12, wall), 1) << " per wall-s (" << phases.shares() << ")" << std::endl;
      }
    }
    for (size_t k = 0; options.profile_steps > 0 && k < settings.size(); ++k) {
      Trainer trainer(setting_config(model, settings[k]), std::make_unique<MemoryRowSource>(rows, "bench rows"),
                      nullptr, nullptr);
      trainer.step();
      print_profile(trainer, options.profile_steps, model + " " + settings[k].name, out);
    }
    out << "\nmodel " << model << " (samples per second of optimizer steps; ratios to '" << settings[0].name
        << "')\n";
    char line[512];
    std::snprintf(line, sizeof line, "%-10s %9s %10s %10s %9s %9s  %s\n", "setting", "samples", "per CPU-s",
                  "per wall-s", "CPU ratio", "wall ratio", "options; step time by phase");
    out << line;
    for (size_t k = 0; k < table.size(); ++k) {
      const auto& r = table[k];
      std::snprintf(line, sizeof line, "%-10s %9lld %10.1f %10.1f %8.2fx %8.2fx  ", r.setting.c_str(),
                    static_cast<long long>(r.samples), r.per_cpu_second(), r.per_wall_second(),
                    r.per_cpu_second() / table[0].per_cpu_second(), r.per_wall_second() / table[0].per_wall_second());
      out << line << join_words(settings[k].args) << "; " << r.phases.shares() << "\n";
    }
    out << std::endl;
    results.insert(results.end(), table.begin(), table.end());
  }
  return results;
}

namespace {

std::string bench_usage() {
  return "usage: mapfw bench train [options]   (also: mapfw-train bench [options])\n"
         "Trainer throughput: samples per process CPU-second and per wall-second of optimizer steps,\n"
         "for each setting (default: 'old', the models/tiny command's micro-batch 32, fp32, one thread;\n"
         "'new', the faster CPU settings of docs/training.md), settings alternating round by round,\n"
         "with ratios to the first setting. Rows are read into memory before any timing.\n\n"
         "options:\n"
         "  --models LIST      model sizes [tiny,small]\n"
         "  --setting S        NAME:OPTIONS, trainer options over the base (repeatable; replaces the\n"
         "                     defaults), e.g. --setting 'b64:--micro-batch 64 --precision bf16'\n"
         "  --samples N        timed samples per setting, model and round; 0: 2048 tiny, 256 others [0]\n"
         "  --rounds N         rounds [2]\n"
         "  --profile N        then N more steps per setting under libtorch's profiler: self CPU time\n"
         "                     by operator (not part of the timed figures) [0]\n"
         "  --rows N           rows held in memory and cycled [4096]\n"
         "  --shards LIST      rows from these shard files or folders (as mapfw train --shards);\n"
         "                     default: instances LaCAM* solves first (random, mazes; 16-32 agents)\n";
}

std::vector<Row> collect_rows(const std::vector<std::string>& shards, int count, std::ostream& out) {
  std::vector<Row> rows(static_cast<size_t>(count));
  if (!shards.empty()) {
    ShardRowSource source(shards, 1);
    source.next(rows);
    out << "bench train: " << count << " rows from " << source.describe() << std::endl;
    return rows;
  }
  tokens::StreamOptions o;
  o.families = {"random", "mazes"};
  o.agents = {16, 24, 32};
  o.expert.time_ms = 60000;
  o.expert.max_iterations = 2000;  // the same rows on every machine
  o.seed = 1;
  o.threads = 1;
  o.shuffle_rows = static_cast<size_t>(count);
  out << "bench train: solving instances for " << count << " rows (not timed)..." << std::endl;
  StreamRowSource source(o, "bench instances");
  source.next(rows);
  return rows;
}

}  // namespace

int train_bench_main(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  TrainBenchOptions options;
  std::vector<std::string> shards;
  int rows = 4096;
  try {
    for (size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (a == "--help" || a == "-h") {
        out << bench_usage();
        return 0;
      }
      if (i + 1 >= args.size()) throw std::invalid_argument(a + " needs a value (see --help)");
      const std::string v = args[++i];
      const auto whole = [&](int64_t lo) {
        std::istringstream in(v);
        int64_t n = 0;
        in >> n;
        if (in.fail() || !in.eof() || n < lo) {
          throw std::invalid_argument(a + ": '" + v + "' is not a whole number >= " + std::to_string(lo));
        }
        return n;
      };
      if (a == "--models") {
        options.models = split_comma_list(v, "--models");
        for (const std::string& m : options.models)
          if (m != "tiny" && m != "small" && m != "base")
            throw std::invalid_argument("--models: '" + m + "' is not tiny, small or base");
      } else if (a == "--setting") {
        options.settings.push_back(parse_bench_setting(v));
      } else if (a == "--samples") {
        options.samples = whole(0);
      } else if (a == "--rounds") {
        options.rounds = static_cast<int>(whole(1));
      } else if (a == "--profile") {
        options.profile_steps = static_cast<int>(whole(0));
      } else if (a == "--rows") {
        rows = static_cast<int>(whole(1));
      } else if (a == "--shards") {
        for (std::string& s : split_comma_list(v, "--shards")) shards.push_back(std::move(s));
      } else {
        throw std::invalid_argument("unknown option " + a + " (see --help)");
      }
    }
    const auto collected = collect_rows(shards, rows, out);
    run_train_bench(options, collected, out);
    return 0;
  } catch (const InputError& e) {
    err << "mapfw bench train: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << "mapfw bench train: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace mapfw::train
