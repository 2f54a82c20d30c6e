#pragma once
// Runs a command or the built `mapfw` binary as a user would (shared by the CLI tests of every layer).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "process.hpp"
#include "test_files.hpp"

namespace mapfw::test {

struct CommandResult {
  int code;         // the exit status; 128 + signal when the shell itself was killed
  std::string out;  // stdout (and stderr, unless captured apart)
  std::string err;  // stderr when captured apart, else empty
};

// Runs `shell_command` through /bin/sh as given; its stdout in `out`.
inline CommandResult stdout_of(const std::string& shell_command) {
  FILE* p = popen(shell_command.c_str(), "r");
  if (p == nullptr) return {-1, "popen failed: " + shell_command, {}};
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  return {exit_code_of(pclose(p)), out, {}};
}

// Runs `shell_command` through /bin/sh; stdout and stderr together in `out`.
inline CommandResult run_shell(const std::string& shell_command) { return stdout_of(shell_command + " 2>&1"); }

inline CommandResult run_mapfw(const std::string& args) { return run_shell(mapfw_binary() + " " + args); }

// Runs `program args` with stdout in `out` and stderr in `err` (tests that parse stdout).
inline CommandResult run_split(const std::string& program, const std::string& args) {
  const auto err_file = std::filesystem::temp_directory_path() / ("mapfw-cli-" + std::to_string(getpid()) + ".err");
  CommandResult r = stdout_of(program + " " + args + " 2>" + err_file.string());
  r.err = read_file_bytes(err_file);
  std::filesystem::remove(err_file);
  return r;
}

inline CommandResult run_mapfw_split(const std::string& args) { return run_split(mapfw_binary(), args); }

}  // namespace mapfw::test
