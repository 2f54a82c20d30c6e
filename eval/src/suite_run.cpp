// Running a suite family in-process.
#include "mapfw/eval/suite.hpp"

namespace mapfw::eval {

std::vector<SuiteRecord> run_suite_family(const Suite& suite, const SuiteFamily& family, const EvalConfig& base,
                                          const Progress& progress) {
  EvalConfig cfg = base;
  cfg.maps = family.maps;
  cfg.agents = family.agents;
  cfg.seeds = family.seeds;
  cfg.sim = family.sim;
  std::vector<SuiteRecord> out;
  for (auto& r : run_eval(cfg, progress)) out.push_back({suite.name, family.name, std::move(r)});
  return out;
}

}  // namespace mapfw::eval
