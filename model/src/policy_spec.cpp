#include "mapfw/model/policy_spec.hpp"

#include <stdexcept>
#include <string>

namespace mapfw::model {

std::string PolicySpec::solver_name() const {
  std::string s = "mapfw-";
  switch (mode) {
    case Mode::Fast: s += "fast"; break;
    case Mode::Slow: s += "slow" + std::to_string(horizon); break;
    case Mode::Thinking: s += "think" + std::to_string(horizon); break;
  }
  if (sample) s += "+sample";
  if (shield) s += "+shield";
  return s;
}

bool PolicySpec::needs_world_head() const {
  return mode == Mode::Slow || (mode == Mode::Thinking && horizon >= 2);
}

std::string no_world_head_message(const std::string& solver) {
  return "solver '" + solver +
         "' needs the world head, but the model has no world head (a fast-only model, e.g. an imported "
         "MAPF-GPT checkpoint): only mapfw-fast and mapfw-fast+shield run it";
}

PolicySpec PolicySpec::parse(std::string_view solver) {
  const ModelSolverParse parsed = parse_model_solver_name(solver);
  if (!parsed.name)
    throw std::invalid_argument("solver '" + std::string(solver) + "': " + parsed.error + " (" + kModelSolverGrammar + ")");
  const ModelSolverName& n = *parsed.name;
  return PolicySpec{n.mode, n.horizon, n.sample, n.shield};
}

bool is_model_solver(std::string_view solver) { return parse_model_solver_name(solver).name.has_value(); }

}  // namespace mapfw::model
