// mapfw::numpy::Generator against numpy itself: the same seeds and calls in
// Python, compared bit for bit (doubles as their 64-bit patterns).
#include "mapfw/core/numpy_random.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <numeric>
#include <string>
#include <vector>

#include "numpy_oracle.hpp"

namespace mapfw {
namespace {

std::string bits(double x) {
  uint64_t u;
  std::memcpy(&u, &x, sizeof u);
  return std::to_string(u);
}

template <class T>
std::string joined(const std::vector<T>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? " " : "") + std::to_string(v[i]);
  return s;
}

// Seeds that reach past one and two 32-bit entropy words.
std::vector<uint64_t> odd_seeds() {
  return {0, 1, 2, 7, 255, 65535, 4294967295ULL, 4294967296ULL, 4294967297ULL, 123456789012345ULL,
          9223372036854775807ULL, 18446744073709551615ULL};
}

const char* kSeedScript = R"PY(
import sys, numpy as np
seeds = [int(s) for s in sys.argv[1:]] + list(range(2000))
for s in seeds:
    words = np.random.SeedSequence(s).generate_state(8, np.uint32)
    g = np.random.default_rng(s)
    raw = [int(g.bit_generator.random_raw()) for _ in range(3)]
    print(s, ' '.join(str(int(w)) for w in words), ' '.join(map(str, raw)))
)PY";

TEST(NumpyRandom, SeedSequenceAndPcg64MatchNumpy) {
  std::string args;
  for (uint64_t s : odd_seeds()) args += std::to_string(s) + " ";
  const auto expected = test::numpy_lines(kSeedScript, args);
  std::vector<uint64_t> seeds = odd_seeds();
  for (uint64_t s = 0; s < 2000; ++s) seeds.push_back(s);
  std::vector<std::string> ours;
  for (uint64_t s : seeds) {
    numpy::Pcg64 bits(s);
    std::vector<uint64_t> raw;
    for (int i = 0; i < 3; ++i) raw.push_back(bits.next64());
    ours.push_back(std::to_string(s) + " " + joined(numpy::seed_sequence_state(s, 8)) + " " + joined(raw));
  }
  test::expect_same_lines(expected, ours);
}

// Shuffles of every size 0..96 (masks of every width up to 7 bits), as an
// ndarray and as a list, each followed by calls that see the 32-bit buffer the
// shuffle left behind.
const char* kShuffleScript = R"PY(
import numpy as np
for s in range(3000):
    n = s % 97
    g = np.random.default_rng(s)
    a = np.arange(n)
    g.shuffle(a)
    l = list(range(n))
    g.shuffle(l)
    after = [int(g.integers(0, 10)), int(g.integers(-5, 2**33)), int(g.integers(0, 1))]
    print(' '.join(map(str, a)), '|', ' '.join(map(str, l)), '|', ' '.join(map(str, after)))
)PY";

TEST(NumpyRandom, ShuffleMatchesNumpy) {
  const auto expected = test::numpy_lines(kShuffleScript);
  std::vector<std::string> ours;
  for (uint64_t s = 0; s < 3000; ++s) {
    const int n = static_cast<int>(s % 97);
    numpy::Generator g(s);
    std::vector<int> a(n), l(n);
    std::iota(a.begin(), a.end(), 0);
    std::iota(l.begin(), l.end(), 0);
    g.shuffle(a);
    g.shuffle(l);
    std::vector<int64_t> after;
    after.push_back(g.integers(0, 10));
    after.push_back(g.integers(-5, int64_t{1} << 33));
    after.push_back(g.integers(0, 1));
    ours.push_back(joined(a) + " | " + joined(l) + " | " + joined(after));
  }
  test::expect_same_lines(expected, ours);
}

// Large shuffles (masks up to 18 bits, long rejection runs), compared as an
// order-sensitive hash of the whole permutation.
const char* kBigShuffleScript = R"PY(
import numpy as np
M = (1 << 64) - 1
for s, n in [(0, 1000), (1, 4096), (2, 4097), (3, 65536), (4, 65537), (5, 200003)]:
    a = np.arange(n)
    np.random.default_rng(s).shuffle(a)
    h = 0
    for v in a.tolist():
        h = (h * 1000003 + v) & M
    print(s, n, h, int(a[0]), int(a[-1]))
)PY";

TEST(NumpyRandom, LargeShuffleMatchesNumpy) {
  const auto expected = test::numpy_lines(kBigShuffleScript);
  std::vector<std::string> ours;
  const std::pair<uint64_t, int> cases[] = {{0, 1000}, {1, 4096}, {2, 4097}, {3, 65536}, {4, 65537}, {5, 200003}};
  for (auto [s, n] : cases) {
    std::vector<int> a(n);
    std::iota(a.begin(), a.end(), 0);
    numpy::Generator(s).shuffle(a);
    uint64_t h = 0;
    for (int v : a) h = h * 1000003 + static_cast<uint64_t>(v);
    ours.push_back(std::to_string(s) + " " + std::to_string(n) + " " + std::to_string(h) + " " + std::to_string(a.front()) +
                   " " + std::to_string(a.back()));
  }
  test::expect_same_lines(expected, ours);
}

// integers over ranges that take each of numpy's paths: one value (no draw),
// 32-bit Lemire, exactly 2^32 values, 64-bit Lemire, a negative low; then
// random(), choice of one element and integers with size.
const char* kIntegersScript = R"PY(
import numpy as np, struct
ranges = [(0, 1), (0, 2), (0, 3), (0, 10), (-7, 7), (0, 1000003), (0, 2**31), (0, 2**32 - 1), (0, 2**32),
          (0, 2**32 + 1), (-2**40, 2**40), (0, 2**62 + 12345), (-2**63, 2**63 - 1)]
def bits(x):
    return struct.unpack('<Q', struct.pack('<d', x))[0]
for s in range(1500):
    g = np.random.default_rng(s)
    out = [int(g.integers(lo, hi)) for lo, hi in ranges]
    out.append(bits(g.random()))
    out.append(int(g.choice(s % 50 + 1)))
    out.append(int(g.choice([10, 20, 30, 40, 50, 60, 70])))
    out += [int(x) for x in g.integers(3, 3 + s % 1000 + 1, size=5)]
    out.append(bits(g.random()))
    print(' '.join(map(str, out)))
)PY";

TEST(NumpyRandom, IntegersRandomChoiceMatchNumpy) {
  const auto expected = test::numpy_lines(kIntegersScript);
  const std::pair<int64_t, int64_t> ranges[] = {{0, 1},
                                                {0, 2},
                                                {0, 3},
                                                {0, 10},
                                                {-7, 7},
                                                {0, 1000003},
                                                {0, int64_t{1} << 31},
                                                {0, (int64_t{1} << 32) - 1},
                                                {0, int64_t{1} << 32},
                                                {0, (int64_t{1} << 32) + 1},
                                                {-(int64_t{1} << 40), int64_t{1} << 40},
                                                {0, (int64_t{1} << 62) + 12345},
                                                {INT64_MIN, INT64_MAX}};
  std::vector<std::string> ours;
  for (uint64_t s = 0; s < 1500; ++s) {
    numpy::Generator g(s);
    std::string line;
    for (auto [lo, hi] : ranges) line += std::to_string(g.integers(lo, hi)) + " ";
    line += bits(g.random()) + " ";
    line += std::to_string(g.choice(static_cast<int64_t>(s % 50 + 1))) + " ";
    line += std::to_string((g.choice(7) + 1) * 10) + " ";
    for (int64_t x : g.integers(3, 3 + static_cast<int64_t>(s % 1000) + 1, 5)) line += std::to_string(x) + " ";
    line += bits(g.random());
    ours.push_back(line);
  }
  test::expect_same_lines(expected, ours);
}

// binomial(n, p, shape) in the inversion regime, both sides of p = 0.5 and
// the edges 0 and 1, as POGEMA's generate_obstacles draws a grid.
const char* kBinomialScript = R"PY(
import numpy as np
cases = [(1, 0.0), (1, 0.1), (1, 0.2), (1, 0.3), (1, 0.5), (1, 0.7), (1, 0.95), (1, 1.0), (5, 0.3), (20, 0.6), (60, 0.45)]
for s in range(400):
    g = np.random.default_rng(s)
    out = []
    for n, p in cases:
        out += [int(x) for x in g.binomial(n, p, (3, 7)).ravel()]
    print(' '.join(map(str, out)))
)PY";

TEST(NumpyRandom, BinomialMatchesNumpy) {
  const auto expected = test::numpy_lines(kBinomialScript);
  const std::pair<int64_t, double> cases[] = {{1, 0.0}, {1, 0.1}, {1, 0.2},  {1, 0.3}, {1, 0.5},  {1, 0.7},
                                              {1, 0.95}, {1, 1.0}, {5, 0.3}, {20, 0.6}, {60, 0.45}};
  std::vector<std::string> ours;
  for (uint64_t s = 0; s < 400; ++s) {
    numpy::Generator g(s);
    std::vector<int64_t> out;
    for (auto [n, p] : cases)
      for (int64_t x : g.binomial(n, p, 21)) out.push_back(x);
    ours.push_back(joined(out));
  }
  test::expect_same_lines(expected, ours);
}

TEST(NumpyRandom, RefusesWhatItDoesNotImplement) {
  numpy::Generator g(0);
  EXPECT_THROW(g.binomial(1000, 0.5), std::invalid_argument);  // numpy's BTPE regime
  EXPECT_THROW(g.binomial(1, 1.5), std::invalid_argument);
  EXPECT_THROW(g.integers(5, 5), std::invalid_argument);
  EXPECT_THROW(g.choice(0), std::invalid_argument);
}

}  // namespace
}  // namespace mapfw
