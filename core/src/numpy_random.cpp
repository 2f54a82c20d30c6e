#include "mapfw/core/numpy_random.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mapfw::numpy {

namespace {
// SeedSequence's constants (numpy/random/bit_generator.pyx).
constexpr uint32_t kInitA = 0x43b0d7e5, kMultA = 0x931e8875;
constexpr uint32_t kInitB = 0x8b51f9dd, kMultB = 0x58f38ded;
constexpr uint32_t kMixMultL = 0xca01f9dd, kMixMultR = 0x4973f715;
constexpr int kXShift = 16;
constexpr size_t kPoolSize = 4;

uint32_t hashmix(uint32_t value, uint32_t& hash_const) {
  value ^= hash_const;
  hash_const *= kMultA;
  value *= hash_const;
  value ^= value >> kXShift;
  return value;
}

uint32_t mix(uint32_t x, uint32_t y) {
  uint32_t r = kMixMultL * x - kMixMultR * y;
  r ^= r >> kXShift;
  return r;
}

// An integer seed as numpy coerces it: its 32-bit words, least significant
// first; 0 is one zero word.
std::vector<uint32_t> entropy_words(uint64_t seed) {
  std::vector<uint32_t> w;
  if (seed == 0) w.push_back(0);
  for (; seed > 0; seed >>= 32) w.push_back(static_cast<uint32_t>(seed));
  return w;
}

// PCG's default 128-bit multiplier.
constexpr unsigned __int128 kPcgMult =
    (static_cast<unsigned __int128>(0x2360ED051FC65DA4ULL) << 64) | 0x4385DF649FCCF645ULL;
}  // namespace

std::vector<uint32_t> seed_sequence_state(uint64_t seed, size_t words) {
  const std::vector<uint32_t> entropy = entropy_words(seed);
  uint32_t pool[kPoolSize];
  uint32_t hash_const = kInitA;
  for (size_t i = 0; i < kPoolSize; ++i) pool[i] = hashmix(i < entropy.size() ? entropy[i] : 0, hash_const);
  for (size_t src = 0; src < kPoolSize; ++src)
    for (size_t dst = 0; dst < kPoolSize; ++dst)
      if (src != dst) pool[dst] = mix(pool[dst], hashmix(pool[src], hash_const));
  for (size_t src = kPoolSize; src < entropy.size(); ++src)
    for (size_t dst = 0; dst < kPoolSize; ++dst) pool[dst] = mix(pool[dst], hashmix(entropy[src], hash_const));

  std::vector<uint32_t> out(words);
  hash_const = kInitB;
  for (size_t i = 0; i < words; ++i) {
    uint32_t v = pool[i % kPoolSize];
    v ^= hash_const;
    hash_const *= kMultB;
    v *= hash_const;
    v ^= v >> kXShift;
    out[i] = v;
  }
  return out;
}

Pcg64::Pcg64(uint64_t seed) {
  // generate_state(4, uint64): four little-endian pairs of 32-bit words; the
  // first two are the state's high and low halves, the last two the stream's.
  const std::vector<uint32_t> w = seed_sequence_state(seed, 8);
  uint64_t v[4];
  for (int i = 0; i < 4; ++i) v[i] = static_cast<uint64_t>(w[2 * i]) | (static_cast<uint64_t>(w[2 * i + 1]) << 32);
  const unsigned __int128 init_state = (static_cast<unsigned __int128>(v[0]) << 64) | v[1];
  const unsigned __int128 init_seq = (static_cast<unsigned __int128>(v[2]) << 64) | v[3];
  // pcg_setseq_128_srandom_r.
  state_ = 0;
  inc_ = (init_seq << 1) | 1u;
  state_ = state_ * kPcgMult + inc_;
  state_ += init_state;
  state_ = state_ * kPcgMult + inc_;
}

uint64_t Pcg64::next64() {
  state_ = state_ * kPcgMult + inc_;
  const uint64_t hi = static_cast<uint64_t>(state_ >> 64), lo = static_cast<uint64_t>(state_);
  const unsigned rot = static_cast<unsigned>(state_ >> 122);
  const uint64_t x = hi ^ lo;
  return (x >> rot) | (x << ((64 - rot) & 63));
}

uint32_t Pcg64::next32() {
  if (has_uint32_) {
    has_uint32_ = false;
    return uinteger_;
  }
  const uint64_t next = next64();
  has_uint32_ = true;
  uinteger_ = static_cast<uint32_t>(next >> 32);
  return static_cast<uint32_t>(next);
}

uint64_t Generator::random_interval(uint64_t max) {
  if (max == 0) return 0;
  uint64_t mask = max;
  for (int s = 1; s <= 32; s *= 2) mask |= mask >> s;
  uint64_t value;
  if (max <= 0xffffffffULL) {
    while ((value = (bits_.next32() & mask)) > max) {
    }
  } else {
    while ((value = (bits_.next64() & mask)) > max) {
    }
  }
  return value;
}

uint64_t Generator::bounded_lemire(uint64_t rng) {
  // random_bounded_uint64_fill's cases for one value, use_masked = false.
  if (rng == 0) return 0;
  if (rng <= 0xffffffffULL) {
    if (rng == 0xffffffffULL) return bits_.next32();
    const uint32_t excl = static_cast<uint32_t>(rng) + 1;
    uint64_t m = static_cast<uint64_t>(bits_.next32()) * excl;
    uint32_t leftover = static_cast<uint32_t>(m);
    if (leftover < excl) {
      const uint32_t threshold = (UINT32_MAX - static_cast<uint32_t>(rng)) % excl;
      while (leftover < threshold) {
        m = static_cast<uint64_t>(bits_.next32()) * excl;
        leftover = static_cast<uint32_t>(m);
      }
    }
    return m >> 32;
  }
  if (rng == UINT64_MAX) return bits_.next64();
  const uint64_t excl = rng + 1;
  unsigned __int128 m = static_cast<unsigned __int128>(bits_.next64()) * excl;
  uint64_t leftover = static_cast<uint64_t>(m);
  if (leftover < excl) {
    const uint64_t threshold = (UINT64_MAX - rng) % excl;
    while (leftover < threshold) {
      m = static_cast<unsigned __int128>(bits_.next64()) * excl;
      leftover = static_cast<uint64_t>(m);
    }
  }
  return static_cast<uint64_t>(m >> 64);
}

int64_t Generator::integers(int64_t low, int64_t high) {
  if (high <= low)
    throw std::invalid_argument("integers: high (" + std::to_string(high) + ") must exceed low (" + std::to_string(low) + ")");
  // numpy works on the closed range [low, high - 1] and draws nothing when it
  // holds one value.
  const uint64_t rng = static_cast<uint64_t>(high) - static_cast<uint64_t>(low) - 1;
  return static_cast<int64_t>(static_cast<uint64_t>(low) + bounded_lemire(rng));
}

std::vector<int64_t> Generator::integers(int64_t low, int64_t high, size_t n) {
  std::vector<int64_t> out(n);
  for (auto& x : out) x = integers(low, high);
  return out;
}

int64_t Generator::choice(int64_t n) {
  if (n <= 0) throw std::invalid_argument("choice: 'a' cannot be empty");
  return integers(0, n);
}

int64_t Generator::binomial_inversion(int64_t n, double p) {
  if (!has_binomial_ || nsave_ != n || psave_ != p) {
    has_binomial_ = true;
    nsave_ = n;
    psave_ = p;
    q_ = 1.0 - p;
    qn_ = std::exp(static_cast<double>(n) * std::log(q_));
    const double np = static_cast<double>(n) * p;
    bound_ = static_cast<int64_t>(std::min(static_cast<double>(n), np + 10.0 * std::sqrt(np * q_ + 1)));
  }
  int64_t x = 0;
  double px = qn_;
  double u = bits_.next_double();
  while (u > px) {
    ++x;
    if (x > bound_) {
      x = 0;
      px = qn_;
      u = bits_.next_double();
    } else {
      u -= px;
      px = (static_cast<double>(n - x + 1) * p * px) / (static_cast<double>(x) * q_);
    }
  }
  return x;
}

int64_t Generator::binomial(int64_t n, double p) {
  if (n < 0 || !(p >= 0.0 && p <= 1.0))
    throw std::invalid_argument("binomial: n must be >= 0 and p in [0, 1], got n " + std::to_string(n) + ", p " + std::to_string(p));
  if (n == 0 || p == 0.0) return 0;
  if (p <= 0.5) {
    if (p * static_cast<double>(n) <= 30.0) return binomial_inversion(n, p);
  } else {
    const double q = 1.0 - p;
    if (q * static_cast<double>(n) <= 30.0) return n - binomial_inversion(n, q);
  }
  throw std::invalid_argument("binomial: n * min(p, 1-p) > 30 needs numpy's BTPE sampler, which is not implemented");
}

std::vector<int64_t> Generator::binomial(int64_t n, double p, size_t count) {
  std::vector<int64_t> out(count);
  for (auto& x : out) x = binomial(n, p);
  return out;
}

}  // namespace mapfw::numpy
