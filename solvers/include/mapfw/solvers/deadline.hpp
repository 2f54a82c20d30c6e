#pragma once
// A budget started when a solver call begins, so that everything it does
// (distance tables included) counts against the caller's limit.
//
// The clock is wall time, or, for benchmarks on a shared machine, the
// process's CPU time divided by the solver's thread count: that approximates
// the wall time the run would take with its threads on otherwise idle cores.
// A test can hand in a clock of its own, so that what the budget does is
// checked without timing anything on a shared machine.
#include <chrono>
#include <ctime>
#include <functional>
#include <utility>

namespace mapfw::solvers {

class Deadline {
 public:
  // The clock: milliseconds on any fixed origin; called from every thread that
  // consults the deadline. Empty: wall or CPU time as above.
  using Clock = std::function<double()>;

  explicit Deadline(double limit_ms, bool cpu_clock = false, int threads = 1, Clock clock = {})
      : clock_(std::move(clock)),
        cpu_clock_(cpu_clock),
        threads_(threads < 1 ? 1 : threads),
        limit_ms_(limit_ms),
        start_ms_(now_ms()) {}
  double elapsed_ms() const { return now_ms() - start_ms_; }
  double limit_ms() const { return limit_ms_; }
  bool expired() const { return elapsed_ms() >= limit_ms_; }
  double remaining_ms() const { return limit_ms_ - elapsed_ms(); }

 private:
  double now_ms() const {
    if (clock_) return clock_();
    if (cpu_clock_) {
      timespec ts{};
      clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
      return (static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6) / threads_;
    }
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }
  Clock clock_;
  bool cpu_clock_;
  int threads_;
  double limit_ms_;
  double start_ms_;
};

}  // namespace mapfw::solvers
