// The bf16 and int8 engines (docs/model.md, "Precision"): the kernels against a
// scalar reference of the same arithmetic, on the awkward shapes the network has
// (5 and 67 outputs, one-row products, rows not a multiple of the tile), and the
// engines against the fp32 reference on a whole network.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>

#include "../../model/src/lowp_gemm.hpp"
#include "mapfw/model/engine.hpp"

using namespace mapfw::model;

namespace {

float from_bf16(uint16_t h) { return std::bit_cast<float>(static_cast<uint32_t>(h) << 16); }

std::vector<float> random_matrix(int rows, int cols, uint32_t seed, float scale = 1.0f) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> d(0.0f, scale);
  std::vector<float> m(static_cast<size_t>(rows) * cols);
  for (float& x : m) x = d(rng);
  return m;
}

struct Shape {
  int m, n, k;
};
// The engine's shapes and their edges: odd k, n below and past one 16-column block, m = 1.
const Shape kShapes[] = {{256, 480, 160}, {1, 160, 160}, {13, 5, 64}, {256, 67, 64}, {9, 17, 7}, {8, 33, 3}, {256, 32, 256}};

}  // namespace

TEST(LowPrecision, RoundsToNearestEven) {
  EXPECT_EQ(lowp::to_bf16(1.0f), 0x3f80);
  EXPECT_EQ(lowp::to_bf16(std::bit_cast<float>(0x3f808000u)), 0x3f80);  // a tie rounds to even (down)
  EXPECT_EQ(lowp::to_bf16(std::bit_cast<float>(0x3f818000u)), 0x3f82);  // a tie rounds to even (up)
  EXPECT_EQ(lowp::to_bf16(std::bit_cast<float>(0x3f808001u)), 0x3f81);
  EXPECT_TRUE(std::isnan(from_bf16(lowp::to_bf16(std::nanf("")))));
}

TEST(LowPrecision, Bf16ProductIsTheProductOfTheRoundedInputs) {
  if (!lowp::cpu_has_bf16()) GTEST_SKIP() << "this CPU has no AVX512_BF16";
  for (const Shape& s : kShapes) {
    const auto a = random_matrix(s.m, s.k, 1), w = random_matrix(s.n, s.k, 2);
    lowp::PackedBf16 p;
    lowp::pack_bf16(w.data(), s.n, s.k, s.k, 1, p);
    lowp::Scratch scratch;
    for (bool accumulate : {false, true}) {
      std::vector<float> c(static_cast<size_t>(s.m) * (s.n + 3), 0.5f);  // ldc > n: columns past n stay untouched
      lowp::gemm_bf16(a.data(), s.m, s.k, p, c.data(), s.n + 3, accumulate, scratch);
      for (int i = 0; i < s.m; ++i)
        for (int j = 0; j < s.n + 3; ++j) {
          const float got = c[static_cast<size_t>(i) * (s.n + 3) + j];
          if (j >= s.n) {
            ASSERT_EQ(got, 0.5f) << "column " << j << " past n = " << s.n << " was written";
            continue;
          }
          double want = accumulate ? 0.5 : 0.0, magnitude = 0;
          for (int t = 0; t < s.k; ++t) {
            const double x = from_bf16(lowp::to_bf16(a[i * s.k + t])) * from_bf16(lowp::to_bf16(w[j * s.k + t]));
            want += x;
            magnitude += std::abs(x);
          }
          ASSERT_NEAR(got, want, 1e-5 * magnitude + 1e-6) << s.m << "x" << s.n << "x" << s.k << " at " << i << "," << j;
        }
    }
  }
}

// Keys and values are packed from rows and from columns of the activations: the
// packing of a matrix does not depend on its storage order.
TEST(LowPrecision, PackingFromRowsOrColumnsGivesTheSameLayout) {
  for (const Shape& s : kShapes) {
    const auto w = random_matrix(s.n, s.k, 9);
    std::vector<float> t(w.size());  // w transposed: t[j * n + i] = w[i * k + j]
    for (int i = 0; i < s.n; ++i)
      for (int j = 0; j < s.k; ++j) t[static_cast<size_t>(j) * s.n + i] = w[static_cast<size_t>(i) * s.k + j];
    lowp::PackedBf16 a, b;
    lowp::pack_bf16(w.data(), s.n, s.k, s.k, 1, a);
    lowp::pack_bf16(t.data(), s.n, s.k, 1, s.n, b);
    ASSERT_EQ(a.data.size(), b.data.size());
    EXPECT_TRUE(a.data == b.data) << s.n << "x" << s.k;
    for (size_t q = 0; q < 2 * static_cast<size_t>(a.pairs) * lowp::kLanes; ++q)  // the first block, element by element
      ASSERT_EQ(a.data[q], q / 2 / lowp::kLanes * 2 + q % 2 < static_cast<size_t>(s.k) && q / 2 % lowp::kLanes < static_cast<size_t>(s.n)
                               ? lowp::to_bf16(w[(q / 2 % lowp::kLanes) * s.k + q / 2 / lowp::kLanes * 2 + q % 2])
                               : 0)
          << q;
  }
}

TEST(LowPrecision, Int8ProductIsTheExactIntegerProductScaled) {
  if (!lowp::cpu_has_int8()) GTEST_SKIP() << "this CPU has no AVX512_VNNI";
  for (const Shape& s : kShapes) {
    const auto a = random_matrix(s.m, s.k, 3), w = random_matrix(s.n, s.k, 4, 0.05f);
    lowp::PackedInt8 p;
    lowp::pack_int8(w.data(), s.n, s.k, s.k, p);
    lowp::Scratch scratch;
    std::vector<float> c(static_cast<size_t>(s.m) * s.n);
    lowp::gemm_int8(a.data(), s.m, s.k, p, c.data(), s.n, false, scratch);
    for (int i = 0; i < s.m; ++i) {
      float max_a = 0;
      for (int t = 0; t < s.k; ++t) max_a = std::max(max_a, std::abs(a[i * s.k + t]));
      const float sa = max_a / 127.0f;
      for (int j = 0; j < s.n; ++j) {
        float max_w = 0;
        for (int t = 0; t < s.k; ++t) max_w = std::max(max_w, std::abs(w[j * s.k + t]));
        const float sw = max_w / 127.0f;
        int64_t acc = 0;
        double exact = 0;
        for (int t = 0; t < s.k; ++t) {
          acc += static_cast<int64_t>(std::nearbyint(a[i * s.k + t] * (127.0f / max_a))) *
                 static_cast<int64_t>(std::nearbyint(w[j * s.k + t] / sw));
          exact += static_cast<double>(a[i * s.k + t]) * w[j * s.k + t];
        }
        const float want = static_cast<float>(acc) * (sw * sa);
        ASSERT_NEAR(c[static_cast<size_t>(i) * s.n + j], want, 1e-5 * std::abs(want) + 1e-6) << i << "," << j;
        // And the quantized product is near the real one (per-row and per-channel scales).
        ASSERT_NEAR(c[static_cast<size_t>(i) * s.n + j], exact, 0.02 * max_a * max_w * std::sqrt(s.k) + 1e-6);
      }
    }
  }
}

TEST(LowPrecision, ParsesAndNamesPrecisions) {
  for (Precision p : {Precision::Fp32, Precision::Bf16, Precision::Int8}) EXPECT_EQ(parse_precision(precision_name(p)), p);
  EXPECT_THROW(parse_precision("fp16"), std::invalid_argument);
  EXPECT_TRUE(cpu_supports(Precision::Fp32));
  for (Precision p : {Precision::Bf16, Precision::Int8})
    EXPECT_EQ(available_precision(p), cpu_supports(p) ? p : Precision::Fp32);
}

// The whole network: each engine near fp32, its action the fp32 action on most
// observations, and its logits independent of the batch bit for bit, as in fp32.
TEST(LowPrecision, EnginesFollowTheFp32Engine) {
  auto w = std::make_shared<const Weights>(random_weights(ModelConfig::tiny(), 5));
  const int batch = 24;
  std::vector<uint8_t> tokens(batch * 256);
  std::mt19937 rng(7);
  for (auto& t : tokens) t = static_cast<uint8_t>(rng() % 67);
  std::vector<float> sre(tokens.size() * 3, 0.25f);
  Engine ref(w, {.threads = 2});
  std::vector<float> ra(batch * 5), rw(tokens.size() * 67);
  ref.hybrid(tokens, sre, ra, rw);
  for (Precision p : {Precision::Bf16, Precision::Int8}) {
    if (!cpu_supports(p)) continue;
    Engine e(w, {.threads = 2, .precision = p});
    EXPECT_EQ(e.precision(), p);
    std::vector<float> a(batch * 5), wl(tokens.size() * 67);
    e.hybrid(tokens, sre, a, wl);
    double max_action = 0, max_world = 0, spread = 0;
    for (size_t i = 0; i < a.size(); ++i) max_action = std::max(max_action, double(std::abs(a[i] - ra[i])));
    for (size_t i = 0; i < wl.size(); ++i) max_world = std::max(max_world, double(std::abs(wl[i] - rw[i])));
    for (float x : rw) spread = std::max(spread, double(std::abs(x)));
    EXPECT_GT(max_world, 0.0) << precision_name(p) << " computed exactly the fp32 logits: not its own kernels";
    EXPECT_LT(max_world, 0.05 * spread) << precision_name(p);
    EXPECT_LT(max_action, 0.05) << precision_name(p);
    // One observation alone gives the same bits as within the batch.
    std::vector<float> one(5), one_world(256 * 67);
    e.hybrid(std::span(tokens).subspan(5 * 256, 256), std::span(sre).subspan(5 * 256 * 3, 256 * 3), one, one_world);
    for (int k = 0; k < 5; ++k) EXPECT_EQ(one[k], a[5 * 5 + k]);
    EXPECT_TRUE(std::equal(one_world.begin(), one_world.end(), wl.begin() + 5 * 256 * 67));
  }
}
