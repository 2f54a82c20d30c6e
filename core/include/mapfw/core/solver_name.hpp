#pragma once
// The grammar of the MAPF-World solvers' names, parsed in one place: the model layer
// (PolicySpec, which policy runs), the protocol (which solvers of a job take its model)
// and, through the model layer, eval's registry all ask this parser, so a name is
// either a model solver everywhere or nowhere (docs/model.md):
//   [mapfw-]MODE[H | :H][+OPTION]...
//   MODE    fast | slow | think | thinking   (think is thinking)
//   H       the horizon of slow and thinking, a whole number in 1..64 (default 2); fast takes none
//   OPTION  sample | argmax | shield   (argmax undoes an earlier sample)
// e.g. "fast", "slow:3", "thinking:2", "think2", "mapfw-slow2+sample", "fast+shield".
// Other solvers ("pibt", "lacam", ...) are not of this grammar. std only.
#include <optional>
#include <string>
#include <string_view>

namespace mapfw {

struct ModelSolverName {
  enum class Mode { Fast, Slow, Thinking };
  Mode mode = Mode::Fast;
  int horizon = 2;      // H of slow and thinking (fast: unused)
  bool sample = false;  // seeded sampling; argmax otherwise
  bool shield = false;  // the PIBT collision shield over the action preferences
  friend bool operator==(const ModelSolverName&, const ModelSolverName&) = default;
};

// The name parsed, or why it is not a model solver's name: `error` names the bad part
// (e.g. "unknown mode 'pibt'", "horizon 'x' is not an integer in 1..64").
struct ModelSolverParse {
  std::optional<ModelSolverName> name;
  std::string error;
};
ModelSolverParse parse_model_solver_name(std::string_view solver);

// What every refusal ends with: the grammar in one line.
inline constexpr const char* kModelSolverGrammar = "expected fast, slow[:H], thinking[:H], optionally +sample, +shield";

}  // namespace mapfw
