#pragma once
// Shared by `mapfw eval` and `mapfw submit`: the --model weight file vetted for
// every solver of the run before any episode runs or anything is uploaded, the
// same check the coordinator makes before it queues a job.
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "mapfw/eval/solver_registry.hpp"

namespace mapfw::app {

// Throws CommandFailed (exit 2) naming `path` when the file cannot be read (read_input_file:
// "--model FILE: cannot open the weight file", or a directory) or when one of `solvers` cannot
// run the model in it ("--model FILE: " and the solver's problem, e.g. Slow on a
// model without a world head). Solvers that take no model are not checked.
inline void check_model_for_solvers(const std::string& path, const std::vector<std::string>& solvers) {
  const std::string bytes = read_input_file("--model", path, "the weight file");
  for (const auto& name : solvers)
    if (const std::string problem = eval::solver_model_problem(name, bytes); !problem.empty())
      throw CommandFailed("--model " + path + ": " + problem, ExitCode::Usage);
}

}  // namespace mapfw::app
