#pragma once
// Running another program (e.g. another mapfw build) as a child and reading what it printed.
// Used by benchmark commands that compare binaries; safe to call from several threads at once.
#include <string>
#include <vector>

namespace mapfw::app {

struct ChildResult {
  int exit_code = -1;  // the child's exit status; 128 + signal when it was killed; -1 if it never ran
  std::string out, err;
  bool timed_out = false;  // killed because it ran past `timeout_s`
  double wall_ms = 0;
};

// Starts argv[0] with `argv` (no shell, no PATH lookup), waits for it and returns its stdout and
// stderr. A child still running after `timeout_s` seconds (wall clock) is killed (SIGKILL).
// Throws std::runtime_error if it cannot be started.
ChildResult run_child(const std::vector<std::string>& argv, double timeout_s);

// Whether `path` names a regular file this process may execute.
bool is_executable_file(const std::string& path);

}  // namespace mapfw::app
