#pragma once
// Running another program (e.g. another mapfw build) as a child and reading what it printed.
// Used by benchmark commands that compare binaries or run a service (bench soak); safe to call
// from several threads at once.
#include <sys/types.h>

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

// A child left running: started with its stdout and stderr in `log_path`, signalled, waited for
// (bounded). The destructor kills (SIGKILL) and reaps a child still running.
class BackgroundChild {
 public:
  // Throws std::runtime_error if it cannot be started.
  BackgroundChild(const std::vector<std::string>& argv, const std::string& log_path);
  ~BackgroundChild();
  BackgroundChild(const BackgroundChild&) = delete;
  BackgroundChild& operator=(const BackgroundChild&) = delete;

  pid_t pid() const { return pid_; }
  bool running() const { return pid_ > 0; }
  void signal(int sig) const;
  // The exit status (128 + signal when killed) once it ends within timeout_ms; -1 if still running.
  int wait(int timeout_ms);
  // SIGKILL and reap.
  int kill_now();
  std::string output() const;  // what it has written so far
  const std::string& log_path() const { return log_; }

 private:
  pid_t pid_ = -1;
  std::string log_;
};

// Whether `path` names a regular file this process may execute.
bool is_executable_file(const std::string& path);

}  // namespace mapfw::app
