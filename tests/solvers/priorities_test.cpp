// Priorities: the merged order LaCAM* computes per node equals a full sort.
#include <gtest/gtest.h>

#include "mapfw/core/generators.hpp"
#include "mapfw/core/rng.hpp"
#include "mapfw/solvers/priorities.hpp"

namespace mapfw::solvers {
namespace {

// Random steps in which agents reach, stay on and leave their goals (and, in
// the second half, some are absent), from the same start; both ways must agree
// on values and order after every step.
TEST(Priorities, MergedOrderEqualsFullSortAfterEveryStep) {
  const Grid g = generate_random_map({}, 4).grid;
  const Instance inst = sample_instance(g, 60, 2);
  const AgentDistances dist(g, inst);
  Priorities sorted(g, inst, dist);
  Priorities merged = sorted;
  std::vector<int> order, expected;
  sorted.sorted_order(order);
  Rng rng(9);
  int dropped_to_fraction = 0;
  for (int step = 0; step < 300; ++step) {
    Config c = inst.starts;
    for (int i = 0; i < inst.size(); ++i) {
      const double u = rng.uniform();
      if (u < 0.4) c[i] = inst.goals[i];
      if (step >= 150 && u > 0.95) c[i] = kNoCell;
      if (c[i] == inst.goals[i] && merged.values()[i] >= 1.0) ++dropped_to_fraction;
    }
    sorted.advance(c, inst.goals);
    sorted.sorted_order(expected);
    merged.advance(c, inst.goals, order);
    ASSERT_EQ(merged.values(), sorted.values()) << "step " << step;
    ASSERT_EQ(order, expected) << "step " << step;
  }
  EXPECT_GT(dropped_to_fraction, 100);  // the merge path was exercised, not only the "off goal" one
}

}  // namespace
}  // namespace mapfw::solvers
