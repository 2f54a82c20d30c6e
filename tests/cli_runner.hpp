#pragma once
// Runs the built `mapfw` binary as a user would (shared by the CLI tests of every layer).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "test_files.hpp"

namespace mapfw::test {

struct CommandResult {
  int code;
  std::string out;  // stdout and stderr together
};

inline CommandResult run_mapfw(const std::string& args) {
  const std::string cmd = std::string(MAPFW_BINARY_DIR) + "/app/mapfw " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = pclose(p);
  return {WEXITSTATUS(status), out};
}

}  // namespace mapfw::test
