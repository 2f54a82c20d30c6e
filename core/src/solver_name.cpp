// The MAPF-World solver-name grammar (solver_name.hpp).
#include "mapfw/core/solver_name.hpp"

#include <charconv>

namespace mapfw {

ModelSolverParse parse_model_solver_name(std::string_view solver) {
  ModelSolverParse out;
  auto fail = [&](std::string why) {
    out.error = std::move(why);
    return out;
  };
  ModelSolverName spec;
  std::string_view rest = solver;
  if (rest.starts_with("mapfw-")) rest.remove_prefix(6);
  const size_t plus = rest.find('+');
  const std::string_view base = rest.substr(0, plus);
  for (std::string_view opts = plus == std::string_view::npos ? "" : rest.substr(plus + 1); !opts.empty();) {
    const size_t next = opts.find('+');
    const std::string_view opt = opts.substr(0, next);
    if (opt == "sample") spec.sample = true;
    else if (opt == "argmax") spec.sample = false;
    else if (opt == "shield") spec.shield = true;
    else return fail("unknown option '+" + std::string(opt) + "'");
    opts = next == std::string_view::npos ? "" : opts.substr(next + 1);
  }
  // The mode word, then an optional horizon written "slow2" or "slow:2".
  std::string_view word = base, number;
  if (const size_t colon = base.find(':'); colon != std::string_view::npos) {
    word = base.substr(0, colon);
    number = base.substr(colon + 1);
    if (number.empty()) return fail("missing horizon after ':'");
  } else if (const size_t digit = base.find_first_of("0123456789"); digit != std::string_view::npos) {
    word = base.substr(0, digit);
    number = base.substr(digit);
  }
  using Mode = ModelSolverName::Mode;
  if (word == "fast") spec.mode = Mode::Fast;
  else if (word == "slow") spec.mode = Mode::Slow;
  else if (word == "thinking" || word == "think") spec.mode = Mode::Thinking;
  else return fail("unknown mode '" + std::string(word) + "'");
  if (!number.empty()) {
    if (spec.mode == Mode::Fast) return fail("fast takes no horizon");
    int h = 0;
    const auto [end, ec] = std::from_chars(number.data(), number.data() + number.size(), h);
    if (ec != std::errc() || end != number.data() + number.size() || h < 1 || h > 64)
      return fail("horizon '" + std::string(number) + "' is not an integer in 1..64");
    spec.horizon = h;
  }
  out.name = spec;
  return out;
}

}  // namespace mapfw
