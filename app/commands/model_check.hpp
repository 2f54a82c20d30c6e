#pragma once
// Shared by `mapfw eval` and `mapfw submit`: the --model weight file vetted for
// every solver of the run before any episode runs or anything is uploaded, the
// same check the coordinator makes before it queues a job.
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "command_registry.hpp"
#include "mapfw/eval/solver_registry.hpp"

namespace mapfw::app {

// Throws CommandFailed (exit 2) naming `path` when the file cannot be read
// ("--model FILE: cannot open the weight file") or when one of `solvers` cannot
// run the model in it ("--model FILE: " and the solver's problem, e.g. Slow on a
// model without a world head). Solvers that take no model are not checked.
inline void check_model_for_solvers(const std::string& path, const std::vector<std::string>& solvers) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CommandFailed("--model " + path + ": cannot open the weight file", 2);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const auto& name : solvers)
    if (const std::string problem = eval::solver_model_problem(name, bytes); !problem.empty())
      throw CommandFailed("--model " + path + ": " + problem, 2);
}

}  // namespace mapfw::app
