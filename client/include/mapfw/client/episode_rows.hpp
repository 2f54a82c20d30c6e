#pragma once
// Service result rows in the order an in-process `mapfw eval` lists its episodes. (A row's
// conversion to the eval layer's record is the protocol's: proto::to_suite_record in
// mapfw/proto/episode_row.hpp.)
#include <vector>

#include "mapfw/v1/service.pb.h"

namespace mapfw::client {

// The rows of one job in the order an in-process `mapfw eval` produces them:
// per solver (in the spec's order), then agents, map, seed (eval::expand_tasks).
// Rows arrive in the protocol's episode order (map, agents, seed, solver).
std::vector<v1::EpisodeRow> in_eval_order(const v1::JobSpec& spec, std::vector<v1::EpisodeRow> rows);

}  // namespace mapfw::client
