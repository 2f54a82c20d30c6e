#pragma once
// Deterministic random numbers: xoshiro256** seeded through splitmix64. The
// standard library's distributions differ between implementations, so every
// draw that decides an instance or a map goes through this class.
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace mapfw {

class Rng {
 public:
  explicit Rng(uint64_t seed = 0) { reseed(seed); }
  void reseed(uint64_t seed);
  uint64_t next();
  // Uniform integer in [0, n), n > 0 (Lemire's method, unbiased).
  uint64_t below(uint64_t n);
  // Uniform integer in [lo, hi].
  int64_t range(int64_t lo, int64_t hi) { return lo + static_cast<int64_t>(below(static_cast<uint64_t>(hi - lo + 1))); }
  // Uniform double in [0, 1).
  double uniform() { return unit(next()); }
  // The top 53 bits of `bits` as a double in [0, 1): of a draw (uniform), or of a derive()
  // hash where a position decides, not a running stream (a resumed run recomputes it).
  static double unit(uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }
  template <class T>
  void shuffle(std::vector<T>& v) {
    for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[below(i)]);
  }
  // A seed for an independent stream derived from this seed and a tag.
  static uint64_t derive(uint64_t seed, uint64_t tag);

 private:
  uint64_t s_[4];
};

}  // namespace mapfw
