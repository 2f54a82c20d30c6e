#include "mapfw/model/policy_spec.hpp"

#include <charconv>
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
  const std::string full(solver);
  auto fail = [&](const std::string& why) {
    throw std::invalid_argument("solver '" + full + "': " + why +
                                " (expected fast, slow[:H], thinking[:H], optionally +sample, +shield)");
  };
  PolicySpec spec;
  std::string_view rest = solver;
  if (rest.starts_with("mapfw-")) rest.remove_prefix(6);
  const size_t plus = rest.find('+');
  std::string_view base = rest.substr(0, plus);
  for (std::string_view opts = plus == std::string_view::npos ? "" : rest.substr(plus + 1); !opts.empty();) {
    const size_t next = opts.find('+');
    const std::string_view opt = opts.substr(0, next);
    if (opt == "sample") spec.sample = true;
    else if (opt == "argmax") spec.sample = false;
    else if (opt == "shield") spec.shield = true;
    else fail("unknown option '+" + std::string(opt) + "'");
    opts = next == std::string_view::npos ? "" : opts.substr(next + 1);
  }
  // The mode word, then an optional horizon written "slow2" or "slow:2".
  std::string_view word = base, number;
  if (const size_t colon = base.find(':'); colon != std::string_view::npos) {
    word = base.substr(0, colon);
    number = base.substr(colon + 1);
    if (number.empty()) fail("missing horizon after ':'");
  } else {
    const size_t digit = base.find_first_of("0123456789");
    if (digit != std::string_view::npos) {
      word = base.substr(0, digit);
      number = base.substr(digit);
    }
  }
  if (word == "fast") spec.mode = Mode::Fast;
  else if (word == "slow") spec.mode = Mode::Slow;
  else if (word == "thinking" || word == "think") spec.mode = Mode::Thinking;
  else fail("unknown mode '" + std::string(word) + "'");
  if (!number.empty()) {
    if (spec.mode == Mode::Fast) fail("fast takes no horizon");
    int h = 0;
    const auto [end, ec] = std::from_chars(number.data(), number.data() + number.size(), h);
    if (ec != std::errc() || end != number.data() + number.size() || h < 1 || h > 64)
      fail("horizon '" + std::string(number) + "' is not an integer in 1..64");
    spec.horizon = h;
  }
  return spec;
}

bool is_model_solver(std::string_view solver) {
  try {
    PolicySpec::parse(solver);
    return true;
  } catch (const std::invalid_argument&) {
    return false;
  }
}

}  // namespace mapfw::model
