#pragma once
// Episode results (eval::SuiteRecord: read from `mapfw eval --out` files with
// eval::read_results_jsonl, or from the service's rows) summarised per family,
// solver and agent count, and written as CSV.
#include <string>
#include <vector>

#include "mapfw/eval/episode_results.hpp"
#include "mapfw/eval/runner.hpp"

namespace mapfw::report {

// eval::aggregate() per family: one row per (solver, agents) within each family.
struct FamilySummary {
  std::string family;
  std::vector<eval::TableRow> rows;
  std::vector<std::string> solvers;  // sorted; a solver's colour is its index here
  std::vector<int> agents;           // sorted, distinct
};
// Families in order of first appearance.
std::vector<FamilySummary> summarize_results(const std::vector<eval::SuiteRecord>& rows);

// family,solver,agents,episodes,skipped,csr,csr_ci95,isr,isr_ci95,soc,soc_ci95,makespan,makespan_ci95,wall_ms,wall_ms_ci95,
// instance_scheme (a solver whose rows are of another scheme than core's kInstanceScheme is labelled "NAME [scheme]")
std::string summary_csv(const std::vector<FamilySummary>& families);
// suite,family,solver,map,map_hash,agents,seed,max_steps,csr,isr,soc,makespan,steps,wall_ms,skipped,instance_scheme
std::string episodes_csv(const std::vector<eval::SuiteRecord>& rows);

}  // namespace mapfw::report
