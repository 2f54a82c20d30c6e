#pragma once
// Two solvers on the same episodes, compared episode by episode: "is Slow(2) better than Fast?",
// "is this checkpoint better than that one?". Each cell's own 95 % interval carries the spread
// between instances (an easy map is easy for both solvers), so two cells' intervals can overlap
// while one solver wins on nearly every instance. The mean of the per-episode differences, with
// its own interval, removes that shared spread; it is the figure to quote for A against B.
#include <string>
#include <vector>

#include "mapfw/core/metrics.hpp"
#include "mapfw/eval/episode_results.hpp"

namespace mapfw::report {

// One family and agent count: the episodes both A and B ran (same family, map, agents, seed,
// horizon and instance scheme).
struct PairedCell {
  std::string family;
  int agents = 0;
  Summary isr_diff, csr_diff;  // of A - B, one value per pair; ci95 as everywhere (1.96 sd / sqrt n)
  double isr_a = 0, isr_b = 0, csr_a = 0, csr_b = 0;  // the two means over the same pairs
  int a_better = 0, equal = 0, b_better = 0;          // pairs by ISR
  int unpaired = 0;  // episodes of A or B in this cell that the other did not run (or skipped)
};

// A and B are labels as summarize_results() gives them: a solver name, or "NAME @HASH" when that
// name ran on several models in `rows` (one solver, two checkpoints). Cells in family order of
// first appearance, then by agents; a cell where neither label ran is left out. Throws
// std::invalid_argument when a label has no episode in `rows` (the message lists the labels there)
// or when one label ran the same episode twice.
std::vector<PairedCell> compare_paired(const std::vector<eval::SuiteRecord>& rows, const std::string& label_a,
                                       const std::string& label_b);

// Plain-text table, a line per cell: family, agents, pairs, the two ISR means, ISR difference ±
// interval, CSR difference ± interval, wins / ties / losses by ISR.
std::string paired_table(const std::vector<PairedCell>& cells, const std::string& label_a, const std::string& label_b);
// The header line of paired_csv.
std::string paired_csv_header();
// One line per cell, under paired_csv_header():
// a,b,family,agents,pairs,unpaired,isr_a,isr_b,isr_diff,isr_diff_ci95,csr_a,csr_b,csr_diff,csr_diff_ci95,a_better,equal,b_better
std::string paired_csv(const std::vector<PairedCell>& cells, const std::string& label_a, const std::string& label_b);

}  // namespace mapfw::report
