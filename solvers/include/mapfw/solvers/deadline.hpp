#pragma once
// A budget started when a solver call begins, so that everything it does
// (distance tables included) counts against the caller's limit.
//
// The clock is wall time, or, for benchmarks on a shared machine, the
// process's CPU time divided by the solver's thread count: that approximates
// the wall time the run would take with its threads on otherwise idle cores.
#include <chrono>
#include <ctime>

namespace mapfw {

class Deadline {
 public:
  explicit Deadline(double limit_ms, bool cpu_clock = false, int threads = 1)
      : cpu_clock_(cpu_clock), threads_(threads < 1 ? 1 : threads), limit_ms_(limit_ms), start_ms_(now_ms()) {}
  double elapsed_ms() const { return now_ms() - start_ms_; }
  double limit_ms() const { return limit_ms_; }
  bool expired() const { return elapsed_ms() >= limit_ms_; }
  double remaining_ms() const { return limit_ms_ - elapsed_ms(); }

 private:
  double now_ms() const {
    if (cpu_clock_) {
      timespec ts{};
      clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
      return (static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6) / threads_;
    }
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }
  bool cpu_clock_;
  int threads_;
  double limit_ms_;
  double start_ms_;
};

}  // namespace mapfw
