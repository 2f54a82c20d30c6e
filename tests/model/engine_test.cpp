// The Eigen engine against an independent double-precision forward pass, an
// analytic case, and batching/threading invariance.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "mapfw/model/engine.hpp"
#include "mapfw/tokens/sre.hpp"
#include "reference_model.hpp"

using namespace mapfw::model;

namespace {

// A plausible observation written by hand: a cost-to-go window that falls
// towards the lower right with a wall, the observer and two neighbours, pads.
std::vector<uint8_t> hand_made_observation(int variant) {
  std::vector<uint8_t> t(256, 66);
  for (int i = 0; i < 11; ++i)
    for (int j = 0; j < 11; ++j) t[i * 11 + j] = (j == 7 && i < 6) ? 41 : static_cast<uint8_t>(20 - (i - 5) - (j - 5) + variant);
  const int agents[3][10] = {{20, 20, 27, 30, 44, 44, 46, 49, 49, 55},
                             {22, 19, 10, 25, 45, 45, 45, 47, 48, 60},
                             {17, 24, 31, 12, 44, 44, 44, 44, 45, 50}};
  for (int a = 0; a < 3; ++a)
    for (int k = 0; k < 10; ++k) t[121 + 10 * a + k] = static_cast<uint8_t>(agents[a][k]);
  t[121 + 10 + 4] = static_cast<uint8_t>(45 + variant % 5);
  return t;
}

// The SRE inputs of an observation, from the tokens layer (the engine's real call site).
std::vector<float> features(const std::vector<uint8_t>& t) {
  std::vector<float> f(256 * 3);
  mapfw::tokens::sre_features(t, f);
  return f;
}

// Random weights with every norm weight moved away from one, so a norm that
// ignored its weight would show.
std::shared_ptr<Weights> test_weights(uint64_t seed) {
  auto w = std::make_shared<Weights>(random_weights(ModelConfig::tiny(), seed));
  for (const TensorSpec& s : w->specs())
    if (s.name.find("ln") != std::string::npos || s.name.find("norm") != std::string::npos) {
      auto t = w->tensor(s.name);
      for (size_t i = 0; i < t.size(); ++i) t[i] = 1.0f + 0.3f * std::sin(static_cast<float>(i) + seed);
    }
  return w;
}

double max_abs(std::span<const float> v) {
  double m = 0;
  for (float x : v) m = std::max(m, static_cast<double>(std::abs(x)));
  return m;
}

}  // namespace

TEST(Engine, FastPathMatchesTheIndependentReference) {
  auto w = test_weights(11);
  Engine engine(w, {.threads = 2});
  for (int variant = 0; variant < 3; ++variant) {
    const auto obs = hand_made_observation(variant);
    std::vector<float> logits(5);
    engine.fast(obs, logits);
    const auto expected = reference::fast_logits(*w, obs);
    for (int a = 0; a < 5; ++a) EXPECT_NEAR(logits[a], expected[a], 1e-4 * (1 + std::abs(expected[a]))) << a;
    EXPECT_GT(max_abs(logits), 1e-3);  // not trivially zero
  }
}

TEST(Engine, WorldPathMatchesTheIndependentReference) {
  auto w = test_weights(12);
  Engine engine(w, {.threads = 2});
  const auto obs = hand_made_observation(1);
  const auto sre = features(obs);
  std::vector<float> action(5), world(256 * 67);
  engine.hybrid(obs, sre, action, world);
  const auto expected = reference::world_logits(*w, obs, sre);
  double worst = 0;
  for (int p = 0; p < 256; ++p)
    for (int v = 0; v < 67; ++v) worst = std::max(worst, std::abs(world[p * 67 + v] - expected[p][v]));
  EXPECT_LT(worst, 1e-4);
  EXPECT_GT(max_abs(world), 0.1);
  const auto fast = reference::fast_logits(*w, obs);
  for (int a = 0; a < 5; ++a) EXPECT_NEAR(action[a], fast[a], 1e-4 * (1 + std::abs(fast[a])));
}

// With every block's weights at zero the blocks are the identity, so the
// action logits are LN(tok_emb[pad] + pos_emb[255]) . tok_emb[a], computed here.
TEST(Engine, IdentityBlocksGiveTheTiedHeadOfTheReadoutEmbedding) {
  auto w = test_weights(13);
  for (const TensorSpec& s : w->specs())
    if (s.name.starts_with("backbone.") && s.name.find("ln") == std::string::npos) {
      auto t = w->tensor(s.name);
      std::fill(t.begin(), t.end(), 0.0f);
    }
  Engine engine(w, {.threads = 1});
  const auto obs = hand_made_observation(0);
  std::vector<float> logits(5);
  engine.fast(obs, logits);
  const int d = w->config().d_model;
  const auto tok = w->tensor("fast.tok_emb"), pos = w->tensor("fast.pos_emb"), g = w->tensor("fast.ln_f.weight");
  std::vector<double> x(d);
  double mean = 0, var = 0;
  for (int e = 0; e < d; ++e) mean += (x[e] = tok[66 * d + e] + pos[255 * d + e]);
  mean /= d;
  for (int e = 0; e < d; ++e) var += (x[e] - mean) * (x[e] - mean);
  var /= d;
  for (int a = 0; a < 5; ++a) {
    double expected = 0;
    for (int e = 0; e < d; ++e) expected += (x[e] - mean) / std::sqrt(var + 1e-5) * g[e] * tok[a * d + e];
    EXPECT_NEAR(logits[a], expected, 1e-5);
  }
}

TEST(Engine, ResultsDoNotDependOnBatchingOrThreads) {
  auto w = test_weights(14);
  const int batch = 7;
  std::vector<uint8_t> tokens;
  std::vector<float> sre;
  for (int b = 0; b < batch; ++b) {
    const auto obs = hand_made_observation(b);
    const auto f = features(obs);
    tokens.insert(tokens.end(), obs.begin(), obs.end());
    sre.insert(sre.end(), f.begin(), f.end());
  }
  Engine one(w, {.threads = 1});
  Engine many(w, {.threads = 2});
  std::vector<float> a1(batch * 5), a2(batch * 5), w1(batch * 256 * 67), w2(batch * 256 * 67), f2(batch * 5);
  one.hybrid(tokens, sre, a1, w1);
  many.hybrid(tokens, sre, a2, w2);
  many.fast(tokens, f2);
  for (size_t i = 0; i < a1.size(); ++i) {
    EXPECT_NEAR(a1[i], a2[i], 1e-5);
    EXPECT_NEAR(a1[i], f2[i], 1e-5);
  }
  double worst = 0;
  for (size_t i = 0; i < w1.size(); ++i) worst = std::max(worst, static_cast<double>(std::abs(w1[i] - w2[i])));
  EXPECT_LT(worst, 1e-5);
  // Different observations give different actions' logits (the batch is not mixed up).
  EXPECT_NE(a2[0], a2[5]);
}

// An observation's logits are bit for bit the same whatever else shares its
// batch. An evaluation runs the episodes of a suite together, so without this a
// sampled or shielded episode would depend on which other cells are in the suite
// (a last-bit difference moves a sampled action, and a rollout amplifies it).
TEST(Engine, AnObservationsLogitsDoNotDependOnItsBatchBitForBit) {
  auto w = test_weights(16);
  std::vector<uint8_t> alone = hand_made_observation(3);
  std::vector<float> sre_alone = features(alone);
  for (int threads : {1, 2}) {
    Engine engine(w, {.threads = threads});
    std::vector<float> a_alone(5), w_alone(256 * 67), f_alone(5);
    engine.hybrid(alone, sre_alone, a_alone, w_alone);
    engine.fast(alone, f_alone);
    for (int batch : {2, 5, 9, 12, 19}) {
      for (int at : {0, batch / 2, batch - 1}) {
        std::vector<uint8_t> tokens;
        std::vector<float> sre;
        for (int b = 0; b < batch; ++b) {
          const auto obs = b == at ? alone : hand_made_observation(b + 7);
          const auto f = features(obs);
          tokens.insert(tokens.end(), obs.begin(), obs.end());
          sre.insert(sre.end(), f.begin(), f.end());
        }
        std::vector<float> a(batch * 5), wl(static_cast<size_t>(batch) * 256 * 67), f(batch * 5);
        engine.hybrid(tokens, sre, a, wl);
        engine.fast(tokens, f);
        SCOPED_TRACE("threads " + std::to_string(threads) + ", batch " + std::to_string(batch) + ", at " +
                     std::to_string(at));
        for (int i = 0; i < 5; ++i) {
          EXPECT_EQ(a[at * 5 + i], a_alone[i]);
          EXPECT_EQ(f[at * 5 + i], f_alone[i]);
        }
        size_t differ = 0;
        for (size_t i = 0; i < w_alone.size(); ++i) differ += wl[static_cast<size_t>(at) * 256 * 67 + i] != w_alone[i];
        EXPECT_EQ(differ, 0u);
      }
    }
  }
}

TEST(Engine, RejectsBadInputWithAClearMessage) {
  Engine engine(test_weights(15), {.threads = 1});
  std::vector<uint8_t> obs = hand_made_observation(0);
  std::vector<float> logits(5);
  obs[130] = 67;
  try {
    engine.fast(obs, logits);
    FAIL() << "token 67 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("position 130"), std::string::npos) << e.what();
  }
  obs.pop_back();
  EXPECT_THROW(engine.fast(obs, logits), std::invalid_argument);
}

// SRE values at known offsets of the hand-made observation (paper §SRE): map
// cells by their fixed offset, agent blocks by position / goal / displacement,
// zeros on the pads.
TEST(Sre, KnownOffsetsOfTheHandMadeObservation) {
  const auto f = features(hand_made_observation(0));
  auto expect_polar = [&](int p, double x, double y) {
    const double r = std::hypot(x, y), th = std::atan2(y, x);
    EXPECT_NEAR(f[p * 3], r, 1e-5) << p;
    EXPECT_NEAR(f[p * 3 + 1], r == 0 ? 0.0 : std::sin(th), 1e-5) << p;
    EXPECT_NEAR(f[p * 3 + 2], r == 0 ? 1.0 : std::cos(th), 1e-5) << p;
  };
  expect_polar(0, -5, -5);   // top-left window cell
  expect_polar(60, 0, 0);    // the centre: (0, 0, 1)
  expect_polar(120, 5, 5);
  expect_polar(16, -4, 0);   // row 1, column 5
  expect_polar(21, -4, 5);   // row 1, column 10
  // Slot 1 of the observation: relative position (2, -1), goal (-10, 5).
  expect_polar(131, 2, -1);
  expect_polar(132, 2, -1);
  expect_polar(133, -10, 5);
  expect_polar(134, -10, 5);
  expect_polar(135, -12, 6);  // displacement goal - position
  expect_polar(140, -12, 6);
  // An absent agent (slot 3) reads as (0, 0); the pads get zeros.
  expect_polar(151, 0, 0);
  for (int p = 251; p < 256; ++p)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(f[p * 3 + k], 0.0f) << p;
}
