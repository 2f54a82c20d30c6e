#pragma once
// Episode results (eval::SuiteRecord: read from `mapfw eval --out` files with
// eval::read_results_jsonl, or from the service's rows) summarised per family,
// solver and agent count, and written as CSV.
#include <map>
#include <string>
#include <vector>

#include "mapfw/eval/episode_results.hpp"
#include "mapfw/eval/runner.hpp"

namespace mapfw::report {

// eval::aggregate() per family: one row per (solver, model, agents) within each family.
struct FamilySummary {
  std::string family;
  std::vector<eval::TableRow> rows;
  std::vector<std::string> solvers;  // sorted labels; a solver's colour is its index here
  std::vector<int> agents;           // sorted, distinct
  // The model each solver label ran on (label -> the model's SHA-256), for the labels that ran one.
  std::map<std::string, std::string> models;
};
// Families in order of first appearance. A cell is keyed by solver name and model: when one
// solver name ran on several models in `rows` (two weight files evaluated with mapfw-fast),
// each model's episodes get their own label, "NAME @HASH" with the shortest prefix (at least 8
// hex digits) of the model's SHA-256 that tells that solver's models apart, and so their own
// row, line and colour. A solver name with one model keeps its plain name.
std::vector<FamilySummary> summarize_results(const std::vector<eval::SuiteRecord>& rows);
// The label summarize_results gives `record`'s episodes (see above), for every record of `rows`.
std::vector<std::string> solver_labels(const std::vector<eval::SuiteRecord>& rows);
// summarize_results with the families sorted by name (the order of `mapfw results`).
std::vector<FamilySummary> summarize_by_family(const std::vector<eval::SuiteRecord>& rows);

// The success-rate table of `mapfw results`: family, solver, agents, episodes, then CSR, ISR,
// SoC and makespan as mean ± 95% confidence interval, one line per row of every family.
std::string summary_table(const std::vector<FamilySummary>& families);
// The same rows as a JSON array: family, solver, instance_scheme, agents, episodes, and
// {mean, ci95} of csr, isr, soc and makespan (csr also {lo, hi}, its 95% Wilson score interval).
std::string summary_json(const std::vector<FamilySummary>& families);

// family,solver,agents,episodes,skipped,csr,csr_ci95,isr,isr_ci95,soc,soc_ci95,makespan,makespan_ci95,wall_ms,wall_ms_ci95,
// instance_scheme (a solver whose rows are of another scheme than core's kInstanceScheme is labelled "NAME [scheme]"),
// csr_lo,csr_hi (CSR's 95% Wilson score interval; new columns go last)
std::string summary_csv(const std::vector<FamilySummary>& families);
// suite,family,solver,map,map_hash,agents,seed,max_steps,csr,isr,soc,makespan,steps,wall_ms,skipped,instance_scheme,
// model_hash (the SHA-256 of a MAPF-World solver's weight file; empty for a solver without a model). New columns
// go last, so a reader of the first ones is unaffected.
std::string episodes_csv(const std::vector<eval::SuiteRecord>& rows);

}  // namespace mapfw::report
