#pragma once
// The JSON lines of a results file (`mapfw eval --out`, `--json`), each parsed.
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace mapfw::test {

inline std::vector<nlohmann::json> json_lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<nlohmann::json> out;
  for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
  return out;
}

}  // namespace mapfw::test
