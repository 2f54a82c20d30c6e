#pragma once
// Waiting for something asynchronous in a test (a job finished, workers registered,
// a process gone): one polling helper with a steady-clock deadline, instead of loops
// that count iterations and so stretch or shrink with the cost of each poll.
#include <chrono>
#include <functional>
#include <thread>

namespace mapfw::test {

// The default limit of a wait. It is a hang guard, not a performance bound: a unit
// test never fails because something was slow, only because it never happened. So it
// is generous, far beyond what any wait needs even on a loaded 2-core machine under a
// sanitizer; a test that reaches it has hung.
inline constexpr std::chrono::milliseconds kHangGuard{120'000};

// Calls `done` every `poll` until it returns true (then returns true) or `limit` has
// passed (then returns false). `done` is called once more after the last pause, so a
// condition that became true during it still counts.
inline bool eventually(const std::function<bool()>& done, std::chrono::milliseconds limit = kHangGuard,
                       std::chrono::milliseconds poll = std::chrono::milliseconds(20)) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(poll);
  }
  return true;
}

}  // namespace mapfw::test
