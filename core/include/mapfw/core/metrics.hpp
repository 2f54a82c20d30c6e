#pragma once
// Episode metrics with the POGEMA benchmark's definitions (SPEC §3) and their
// aggregation over a suite (mean and 95% confidence interval).
#include <vector>

namespace mapfw {

struct EpisodeMetrics {
  double csr = 0.0;    // 1 iff every agent is on its goal at the end
  double isr = 0.0;    // fraction of agents on their goal at the end ("finish": ever reached)
  long soc = 0;        // sum over agents of the step after which it stayed on its goal; failed = steps
  int makespan = 0;    // max of the same
  int steps = 0;       // steps taken
  // The episode's own time: its planning (policy reset and acts) and stepping.
  // Episodes run in a batch are not charged for each other (see run_episodes).
  double wall_ms = 0;
};

struct Summary {
  double mean = 0.0;
  double ci95 = 0.0;  // half-width: 1.96 * sample sd / sqrt(n) (0 for n < 2)
  int n = 0;
};

Summary summarize(const std::vector<double>& values);

// The Wilson score interval of a proportion (95%, z = 1.96): `rate` observed over `n` trials. It
// stays inside [0, 1] and is not empty at 0 or 1, unlike mean ± 1.96 sd / sqrt(n) (a 0.875 ± 0.245
// band over 8 episodes reaches 1.12). {0, 1} for n = 0.
struct Interval {
  double lo = 0, hi = 1;
};
Interval wilson_interval(double rate, int n, double z = 1.96);

}  // namespace mapfw
