#pragma once
// Ctrl-C as a request, for commands whose long work can stop cleanly (`mapfw eval`): the first
// SIGINT or SIGTERM sets a flag that the work polls at its next safe point (it then keeps what it
// finished and says how to go on); the handler is reset by that first signal, so a second Ctrl-C
// ends the process at once.
#include <signal.h>
#include <unistd.h>

#include <atomic>

namespace mapfw::app {

class Interrupt {
 public:
  static void arm() {
    struct sigaction action {};
    action.sa_handler = &Interrupt::handle;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
  }
  static bool requested() { return signal_number().load() != 0; }
  static int signal() { return signal_number().load(); }

 private:
  static std::atomic<int>& signal_number() {
    static std::atomic<int> number{0};  // lock-free: safe to store from a handler
    return number;
  }
  static void handle(int sig) {
    signal_number().store(sig);
    static const char note[] = "\nstopping after the episodes in progress (Ctrl-C again to quit at once)\n";
    [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, note, sizeof note - 1);
  }
};

}  // namespace mapfw::app
