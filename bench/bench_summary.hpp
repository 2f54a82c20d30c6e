#pragma once
// What every benchmark program prints after Google Benchmark's table: its figures as
// ratios to baselines measured in the same run. A program supplies only that summary
// (a function of the run's results) and calls run_benchmarks from main.
#include <benchmark/benchmark.h>

#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace mapfw::bench {

// The results of one run, by benchmark: "BM_Name" or "BM_Name/args" (without the
// iteration, repetition and time suffixes). With repetitions the median is kept.
class BenchResults {
 public:
  void add(const benchmark::BenchmarkReporter::Run& r) {
    if (r.error_occurred) return;
    if (r.run_type == benchmark::BenchmarkReporter::Run::RT_Aggregate && r.aggregate_name != "median") return;
    const std::string key = r.run_name.function_name + (r.run_name.args.empty() ? "" : "/" + r.run_name.args);
    // Later runs replace earlier ones: a median comes after its repetitions.
    auto& e = entries_[key];
    e.time = r.GetAdjustedRealTime();
    for (const auto& [name, counter] : r.counters) e.counters[name] = counter.value;
  }
  // False for a benchmark left out by --benchmark_filter (or failed).
  bool has(const std::string& key) const { return entries_.count(key) > 0; }
  // A counter's value; 0 where the benchmark or the counter is missing.
  double counter(const std::string& key, const std::string& name) const {
    const auto e = entries_.find(key);
    if (e == entries_.end()) return 0.0;
    const auto c = e->second.counters.find(name);
    return c == e->second.counters.end() ? 0.0 : c->second;
  }
  // Real time per iteration in the benchmark's unit; 0 where missing.
  double time(const std::string& key) const {
    const auto e = entries_.find(key);
    return e == entries_.end() ? 0.0 : e->second.time;
  }

 private:
  struct Entry {
    double time = 0;
    std::map<std::string, double> counters;
  };
  std::map<std::string, Entry> entries_;
};

// a / b, or 0 where the baseline is missing.
inline double ratio(double a, double b) { return b > 0 ? a / b : 0.0; }

using Summary = std::function<void(const BenchResults&)>;

class SummaryReporter : public benchmark::ConsoleReporter {
 public:
  explicit SummaryReporter(Summary summary) : summary_(std::move(summary)) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) results_.add(r);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    summary_(results_);
  }

 private:
  Summary summary_;
  BenchResults results_;
};

// main() of a benchmark program: the table, then `summary`.
inline int run_benchmarks(int argc, char** argv, Summary summary) {
  benchmark::Initialize(&argc, argv);
  SummaryReporter reporter(std::move(summary));
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}

}  // namespace mapfw::bench
