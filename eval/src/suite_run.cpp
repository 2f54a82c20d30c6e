// Running a suite family in-process and writing its episodes as JSON lines.
#include "mapfw/eval/suite.hpp"

#include "mapfw/core/json_string.hpp"

namespace mapfw::eval {

std::string suite_record_json(const SuiteRecord& record) {
  // episode_json() is one object on one line; the suite and family go in front.
  const std::string episode = episode_json(record.episode);
  return "{\"suite\":" + json_string(record.suite) + ",\"family\":" + json_string(record.family) + "," + episode.substr(1);
}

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
