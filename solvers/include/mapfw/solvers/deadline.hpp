#pragma once
// A wall-clock budget started when a solver call begins, so that everything it
// does (distance tables included) counts against the caller's limit.
#include <chrono>

namespace mapfw {

class Deadline {
 public:
  explicit Deadline(double limit_ms) : start_(Clock::now()), limit_ms_(limit_ms) {}
  double elapsed_ms() const {
    return std::chrono::duration<double, std::milli>(Clock::now() - start_).count();
  }
  double limit_ms() const { return limit_ms_; }
  bool expired() const { return elapsed_ms() >= limit_ms_; }
  double remaining_ms() const { return limit_ms_ - elapsed_ms(); }

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point start_;
  double limit_ms_;
};

}  // namespace mapfw
