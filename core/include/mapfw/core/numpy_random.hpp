#pragma once
// numpy's `np.random.default_rng(seed)` (numpy 1.17 and later), draw for draw.
//
// POGEMA and its toolbox decide every instance with numpy's Generator, so an
// instance identical to theirs needs the same bits: SeedSequence turns an
// integer seed into PCG64's 128-bit state and increment, PCG64 (XSL-RR) makes
// 64-bit words, and each method below consumes them exactly as numpy's C code
// does: 32-bit draws are the two halves of one buffered 64-bit word (low half
// first), `shuffle` uses masked rejection, `integers` Lemire's method and
// `binomial` the inversion algorithm. docs/core.md describes each step.
// Our own generators keep mapfw::Rng; this class is for numpy's draws only.
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace mapfw::numpy {

// SeedSequence(entropy=seed).generate_state(words, uint32): numpy's entropy
// pool (4 words, hashmix/mix) and its output hashing.
std::vector<uint32_t> seed_sequence_state(uint64_t seed, size_t words);

// PCG64 bit generator (128-bit LCG, XSL-RR output) with numpy's 32-bit buffer.
class Pcg64 {
 public:
  // Seeded as numpy's PCG64(SeedSequence(seed)) is.
  explicit Pcg64(uint64_t seed);
  uint64_t next64();
  uint32_t next32();
  // (next64 >> 11) / 2^53, numpy's next_double.
  double next_double() { return static_cast<double>(next64() >> 11) * (1.0 / 9007199254740992.0); }

 private:
  unsigned __int128 state_ = 0, inc_ = 0;
  bool has_uint32_ = false;
  uint32_t uinteger_ = 0;
};

// numpy's Generator over PCG64: the methods POGEMA and the toolbox call.
class Generator {
 public:
  explicit Generator(uint64_t seed) : bits_(seed) {}

  // Generator.shuffle of a 1-D array or list: for i = n-1 .. 1, swap i with
  // random_interval(i).
  template <class T>
  void shuffle(std::vector<T>& v) {
    for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[random_interval(i - 1)]);
  }
  // Generator.integers(low, high) (high exclusive, int64): one draw.
  int64_t integers(int64_t low, int64_t high);
  // Generator.integers(low, high, size=n).
  std::vector<int64_t> integers(int64_t low, int64_t high, size_t n);
  // Generator.random(): a double in [0, 1).
  double random() { return bits_.next_double(); }
  // Generator.choice(n): one index in [0, n), as choice of one element of a
  // sequence of length n draws it.
  int64_t choice(int64_t n);
  // Generator.binomial(n, p) for the inversion regime (n * min(p, 1-p) <= 30,
  // which covers POGEMA's binomial(1, density)); anything else throws.
  int64_t binomial(int64_t n, double p);
  // Generator.binomial(n, p, size=count): row-major fill of a shape.
  std::vector<int64_t> binomial(int64_t n, double p, size_t count);

  // numpy's random_interval(max): uniform in [0, max] by masked rejection
  // (32-bit draws when max fits in 32 bits).
  uint64_t random_interval(uint64_t max);
  // random_bounded_uint64 with Lemire's method: uniform in [0, rng].
  uint64_t bounded_lemire(uint64_t rng);

 private:
  int64_t binomial_inversion(int64_t n, double p);

  Pcg64 bits_;
  // numpy caches the inversion constants per (n, p); the values are the same
  // whether cached or not, the cache only saves the exp/log.
  bool has_binomial_ = false;
  int64_t nsave_ = 0;
  double psave_ = 0, q_ = 0, qn_ = 0;
  int64_t bound_ = 0;
};

}  // namespace mapfw::numpy
