#pragma once
// Service result rows (v1::EpisodeRow) as the eval and report layers see
// episodes, so `mapfw eval --workers`, `mapfw results` and `mapfw report --db`
// summarise them with the same code as an in-process `mapfw eval`
// (eval::aggregate via report::summarize_results).
#include <string>
#include <vector>

#include "mapfw/eval/runner.hpp"
#include "mapfw/eval/episode_results.hpp"
#include "mapfw/v1/service.pb.h"

namespace mapfw::client {

// `max_steps` is the job's horizon (rows do not repeat it).
eval::EpisodeRecord to_episode_record(const v1::EpisodeRow& row, int max_steps);
eval::SuiteRecord to_result_row(const v1::EpisodeRow& row, const std::string& suite, int max_steps);

// The rows of one job in the order an in-process `mapfw eval` produces them:
// per solver (in the spec's order), then agents, map, seed (eval::expand_tasks).
// Rows arrive in the protocol's episode order (map, agents, seed, solver).
std::vector<v1::EpisodeRow> in_eval_order(const v1::JobSpec& spec, std::vector<v1::EpisodeRow> rows);

}  // namespace mapfw::client
