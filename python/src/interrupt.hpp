#pragma once
// Ctrl-C during a long call. Python's own SIGINT handler only notes the signal and
// acts when the interpreter next runs bytecode, which a thread busy in C++ (with
// the GIL released) never does. While a call runs, an InterruptScope on the main
// thread puts a handler of its own on SIGINT that raises a flag the C++ work polls
// (the solvers through their deadline clock, the service through its wait loop);
// afterwards Python's handler is back and the signal is handed to it, so the user
// gets the usual KeyboardInterrupt (or whatever handler they installed). A process
// that ignores SIGINT, or a call from another thread, is left alone.
#include <pybind11/pybind11.h>

#include <csignal>

namespace mapfw::python {

class InterruptScope {
 public:
  // Construct with the GIL held, before releasing it for the work.
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

  // Whether Ctrl-C came during the scope (any thread may ask, without the GIL).
  static bool interrupted();
  // With the GIL held again: restores Python's handler and, after a Ctrl-C, lets it
  // run (throws pybind11::error_already_set with its KeyboardInterrupt).
  void finish();

 private:
  bool installed_ = false;
  struct sigaction previous_ {};
};

// Records the interpreter's main thread (called once when the module is imported).
void remember_main_thread();

}  // namespace mapfw::python
