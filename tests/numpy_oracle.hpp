#pragma once
// numpy's side of a differential test, produced at run time: a Python script
// run by Debian's /usr/bin/python3 with python3-numpy (scripts/setup.sh), its
// stdout split into lines. No copied tables: what numpy prints today is the
// expectation.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"

namespace mapfw::test {

inline std::vector<std::string> numpy_lines(const std::string& script, const std::string& args = "") {
  TempDir dir;
  const std::string path = dir.file("oracle.py");
  std::ofstream(path) << script;
  const CommandResult r = stdout_of("/usr/bin/python3 " + path + " " + args + " 2>&1");
  EXPECT_EQ(r.code, 0) << "python3 failed:\n" << r.out;
  std::vector<std::string> lines;
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// Line-by-line comparison that names the first differing line.
inline void expect_same_lines(const std::vector<std::string>& numpy, const std::vector<std::string>& ours) {
  ASSERT_EQ(numpy.size(), ours.size()) << "numpy printed " << numpy.size() << " lines, we made " << ours.size();
  for (size_t i = 0; i < numpy.size(); ++i) ASSERT_EQ(numpy[i], ours[i]) << "line " << i;
}

}  // namespace mapfw::test
