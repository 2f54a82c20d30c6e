#include "interrupt.hpp"

#include <pythread.h>

#include <atomic>

namespace mapfw::python {
namespace {

std::atomic<bool> g_interrupted{false};
unsigned long g_main_thread = 0;
int g_depth = 0;  // nested scopes (a callback into Python that calls back into C++); GIL-protected

extern "C" void note_interrupt(int) { g_interrupted.store(true, std::memory_order_relaxed); }

}  // namespace

void remember_main_thread() {
  namespace py = pybind11;
  g_main_thread = py::module_::import("threading").attr("main_thread")().attr("ident").cast<unsigned long>();
}

InterruptScope::InterruptScope() {
  if (g_depth++ > 0 || PyThread_get_thread_ident() != g_main_thread) return;
  struct sigaction current {};
  if (sigaction(SIGINT, nullptr, &current) != 0) return;
  const bool handled = (current.sa_flags & SA_SIGINFO) != 0 || (current.sa_handler != SIG_IGN && current.sa_handler != SIG_DFL);
  if (!handled) return;  // ignored (or default: the process dies anyway)
  struct sigaction ours {};
  ours.sa_handler = note_interrupt;
  sigemptyset(&ours.sa_mask);
  g_interrupted.store(false, std::memory_order_relaxed);
  if (sigaction(SIGINT, &ours, &previous_) == 0) installed_ = true;
}

bool InterruptScope::interrupted() { return g_interrupted.load(std::memory_order_relaxed); }

void InterruptScope::finish() {
  if (!installed_) return;
  sigaction(SIGINT, &previous_, nullptr);
  installed_ = false;
  if (!g_interrupted.exchange(false)) return;
  PyErr_SetInterruptEx(SIGINT);  // as if the signal had come now, to Python's handler
  if (PyErr_CheckSignals() != 0) throw pybind11::error_already_set();
}

InterruptScope::~InterruptScope() {
  --g_depth;
  if (installed_) sigaction(SIGINT, &previous_, nullptr);
}

}  // namespace mapfw::python
