#pragma once
// The wait between retries of the worker's loops (registering, leasing, delivering a
// result): 100 ms, doubled after each failure up to a cap, back to 100 ms on success.
#include <algorithm>

namespace mapfw::worker {

class Backoff {
 public:
  explicit Backoff(int max_ms, int first_ms = 100) : first_(first_ms), max_(max_ms), next_(first_ms) {}
  // The wait for this retry; the next one is twice as long (at most the cap).
  int next() {
    const int now = next_;
    next_ = std::min(next_ * 2, max_);
    return now;
  }
  // The wait the next retry would get, for a log line.
  int peek() const { return next_; }
  void reset() { next_ = first_; }

 private:
  int first_, max_, next_;
};

}  // namespace mapfw::worker
