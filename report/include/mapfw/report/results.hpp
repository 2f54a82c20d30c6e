#pragma once
// Episode rows as `mapfw eval --out` writes them (one JSON object per line,
// eval::suite_record_json) and their summary per family, solver and agent count.
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "mapfw/eval/runner.hpp"

namespace mapfw::report {

struct ResultRow {
  std::string suite, family;  // family "" when the line came from a run without a suite
  eval::EpisodeRecord episode;
};

// Throws InputError naming `source`, the line and the field for a malformed line.
std::vector<ResultRow> parse_results_jsonl(std::istream& in, const std::string& source);
std::vector<ResultRow> read_results_jsonl(const std::string& path);

// eval::aggregate() per family: one row per (solver, agents) within each family.
struct FamilySummary {
  std::string family;
  std::vector<eval::TableRow> rows;
  std::vector<std::string> solvers;  // sorted; a solver's colour is its index here
  std::vector<int> agents;           // sorted, distinct
};
// Families in order of first appearance.
std::vector<FamilySummary> summarize_results(const std::vector<ResultRow>& rows);

// family,solver,agents,episodes,skipped,csr,csr_ci95,isr,isr_ci95,soc,soc_ci95,makespan,makespan_ci95,wall_ms,wall_ms_ci95,
// instance_scheme (a solver whose rows are of another scheme than core's kInstanceScheme is labelled "NAME [scheme]")
std::string summary_csv(const std::vector<FamilySummary>& families);
// suite,family,solver,map,map_hash,agents,seed,max_steps,csr,isr,soc,makespan,steps,wall_ms,skipped,instance_scheme
std::string episodes_csv(const std::vector<ResultRow>& rows);

}  // namespace mapfw::report
