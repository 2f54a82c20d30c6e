#pragma once
// Real child processes for the tests: `mapfw serve` / `mapfw work` and other
// commands started with posix_spawn, their output in a file, stopped by signal.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "eventually.hpp"

extern char** environ;

namespace mapfw::test {

inline std::string mapfw_binary() { return std::string(MAPFW_BINARY_DIR) + "/app/mapfw"; }

// The exit code of a wait status, so that a crash never reads as success.
inline int exit_code_of(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

class Process {
 public:
  Process(std::vector<std::string> args, const std::string& log_path) : log_(log_path) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    const int rc = posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) throw std::runtime_error("cannot start " + args[0]);
  }
  ~Process() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  std::string output() const {
    std::ifstream in(log_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  // Waits (bounded) for `pattern` in the output; returns the first capture group.
  std::optional<std::string> wait_for(const std::string& pattern, int timeout_ms = static_cast<int>(kHangGuard.count())) const {
    const std::regex re(pattern);
    std::optional<std::string> found;
    eventually(
        [&] {
          std::smatch m;
          const std::string out = output();
          if (std::regex_search(out, m, re)) found = m.size() > 1 ? m[1].str() : m[0].str();
          return found.has_value();
        },
        std::chrono::milliseconds(timeout_ms));
    return found;
  }
  void signal(int sig) { kill(pid_, sig); }
  // Exit status after the process ends by itself or by signal (bounded wait; -1 if it hangs).
  int wait(int timeout_ms = static_cast<int>(kHangGuard.count())) {
    int status = 0;
    const bool ended = eventually([&] { return waitpid(pid_, &status, WNOHANG) == pid_; },
                                  std::chrono::milliseconds(timeout_ms), std::chrono::milliseconds(10));
    if (!ended) return -1;
    pid_ = -1;
    return exit_code_of(status);
  }
  void kill_now() {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
  std::string log_;
};

// A fresh folder per test under the build tree.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const auto dir = std::filesystem::path(MAPFW_BINARY_DIR) / "test-scratch" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string write_token(const std::filesystem::path& dir, const std::string& token = "test-secret-token") {
  const auto path = dir / "token";
  std::ofstream(path) << token << "\n";
  std::filesystem::permissions(path, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  return path.string();
}

// Runs a command to completion; returns its exit code and output.
inline std::pair<int, std::string> run_command(const std::vector<std::string>& args, const std::filesystem::path& log,
                                               int timeout_ms = static_cast<int>(kHangGuard.count())) {
  Process p(args, log.string());
  const int rc = p.wait(timeout_ms);
  return {rc, p.output()};
}

}  // namespace mapfw::test
