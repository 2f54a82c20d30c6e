#pragma once
// Roulette-wheel choice among a few options whose weights follow the reward
// each earned recently (adaptive LNS, Ropke & Pisinger 2006; MAPF-LNS, Li et
// al. 2021, picks its neighbourhoods this way). The refiner uses one for the
// kind of neighbourhood, one for its size and one for the SIPP expansion cap,
// each rewarded with the improvement per unit of search work, so each map
// settles on what pays there.
#include <algorithm>
#include <vector>

#include "mapfw/core/rng.hpp"

namespace mapfw::solvers::lns {

class AdaptiveChoice {
 public:
  explicit AdaptiveChoice(int options, double reaction = 0.1) : weights_(options, 1.0), reaction_(reaction) {}
  int choose(Rng& rng) const {
    // Every option keeps a small share, so one that starts to pay is found again.
    const double top = *std::max_element(weights_.begin(), weights_.end());
    const double floor = kFloorShare * top;
    double sum = 0;
    for (double w : weights_) sum += std::max(w, floor);
    double x = rng.uniform() * sum;
    for (size_t i = 0; i + 1 < weights_.size(); ++i) {
      x -= std::max(weights_[i], floor);
      if (x < 0) return static_cast<int>(i);
    }
    return static_cast<int>(weights_.size()) - 1;
  }
  // A weight that earns nothing decays geometrically; on a long plateau (thousands of
  // rounds without a gain, e.g. 10 s on a small instance) it would sink into subnormal
  // doubles, where the ratios between options are lost and arithmetic is slow. Held at
  // kMinWeight instead: options that all earn nothing end up equally likely.
  void reward(int option, double value) {
    weights_[option] = std::max(kMinWeight, (1 - reaction_) * weights_[option] + reaction_ * value);
  }
  const std::vector<double>& weights() const { return weights_; }

 private:
  static constexpr double kFloorShare = 0.02;
  static constexpr double kMinWeight = 1e-30;
  std::vector<double> weights_;
  double reaction_;
};

}  // namespace mapfw::solvers::lns
