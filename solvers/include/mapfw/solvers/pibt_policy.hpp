#pragma once
// Step-wise policies for the simulator (core/policy.hpp), so that the
// evaluation layer can run the expert solvers as baselines:
//  - "pibt": one PIBT step (with swap) per simulator step, priorities carried
//    between steps; absent agents ("finish" mode) are ignored.
//  - "lacam": plans once with LaCAM* at reset (time budget from the options),
//    then follows the plan; it falls back to PIBT steps when there is no plan
//    or the state left the plan.
#include <memory>

#include "mapfw/core/policy.hpp"
#include "mapfw/solvers/solve_types.hpp"

namespace mapfw::solvers {

std::unique_ptr<Policy> make_pibt_policy();
std::unique_ptr<Policy> make_lacam_policy(const SolveOptions& options = {});

}  // namespace mapfw::solvers
