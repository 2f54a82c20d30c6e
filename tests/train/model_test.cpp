// The torch network against the contract and the Eigen engine; the objective
// against the tokens layer's reference formula and a hand-made row.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <tuple>

#include "mapfw/core/errors.hpp"
#include "mapfw/model/engine.hpp"
#include "mapfw/model/weights.hpp"
#include "mapfw/tokens/sre.hpp"
#include "mapfw/train/host_batch.hpp"
#include "mapfw/train/net.hpp"
#include "mapfw/train/objective.hpp"
#include "mapfw/train/weight_transfer.hpp"
#include "test_rows.hpp"

namespace mapfw::train {
namespace {

using model::ModelConfig;

DeviceBatch to_tensors(const HostBatch& b) {
  const int64_t n = b.rows;
  DeviceBatch d;
  auto u8 = torch::TensorOptions().dtype(torch::kUInt8);
  d.tokens = torch::from_blob(const_cast<uint8_t*>(b.tokens.data()), {n, 256}, u8).to(torch::kLong);
  d.sre = torch::from_blob(const_cast<float*>(b.sre.data()), {n, 256, 3}, torch::kFloat32).clone();
  d.action = torch::from_blob(const_cast<uint8_t*>(b.action.data()), {n}, u8).to(torch::kLong);
  d.target_logit = torch::from_blob(const_cast<int16_t*>(b.target_logit.data()), {n, 256}, torch::kInt16).to(torch::kLong);
  d.region = torch::from_blob(const_cast<uint8_t*>(b.region.data()), {n, 256}, u8).to(torch::kLong);
  return d;
}

TEST(TrainNet, ParameterCountsMatchTheContract) {
  for (const char* size : {"tiny", "small", "base"}) {
    const auto config = ModelConfig::preset(size);
    MapfWorldNet net(config);
    const auto count = count_parameters(net);
    EXPECT_EQ(count.total, config.parameter_count()) << size;
    EXPECT_EQ(count.fast_path, config.fast_parameter_count()) << size;
    std::cout << "[ params ] " << size << ": " << count.total << " total, fast path " << count.fast_path << "\n";
  }
  MapfWorldNet small(ModelConfig::small());
  const auto count = count_parameters(small);
  EXPECT_NEAR(count.total / 1e6, 2.85, 0.01);
  EXPECT_NEAR(count.fast_path / 1e6, 1.59, 0.01);
}

TEST(TrainNet, TensorNamesAndShapesAreTheWeightFileTable) {
  const auto config = ModelConfig::tiny();
  MapfWorldNet net(config);
  const auto specs = model::tensor_specs(config);
  auto params = net->named_parameters();
  ASSERT_EQ(params.size(), specs.size());
  for (const auto& spec : specs) {
    auto* tensor = params.find(spec.name);
    ASSERT_NE(tensor, nullptr) << spec.name;
    EXPECT_EQ(tensor->sizes().vec(), spec.shape) << spec.name;
  }
}

TEST(TrainNet, JointForwardEqualsTheTwoPaths) {
  MapfWorldNet net(ModelConfig::tiny());
  net->eval();
  HostBatch host;
  assemble_batch(testing::random_rows(3, 11), host);
  auto batch = to_tensors(host);
  auto joint = net->forward_joint(batch.tokens, batch.sre);
  EXPECT_LT((joint.fast_logits - net->forward_fast(batch.tokens)).abs().max().item<float>(), 1e-5);
  EXPECT_LT((joint.world_logits - net->forward_world(batch.tokens, batch.sre)).abs().max().item<float>(), 1e-5);
  EXPECT_EQ(joint.fast_logits.sizes().vec(), (std::vector<int64_t>{3, 5}));
  EXPECT_EQ(joint.world_logits.sizes().vec(), (std::vector<int64_t>{3, 256, 67}));
}

TEST(TrainNet, RowSoftmaxEqualsTorchSoftmaxAndItsGradient) {
  torch::manual_seed(5);
  // Rows of 256 (the attention's) and of 37 (not a multiple of any vector width).
  for (const int64_t n : {256, 37}) {
    auto x = (torch::randn({3, 2, 7, n}) * 4).requires_grad_();
    auto upstream = torch::randn({3, 2, 7, n});
    auto ours = row_softmax(x);
    auto g_ours = torch::autograd::grad({(ours * upstream).sum()}, {x})[0];
    auto theirs = torch::softmax(x, -1);
    auto g_theirs = torch::autograd::grad({(theirs * upstream).sum()}, {x})[0];
    EXPECT_LT((ours - theirs).abs().max().item<float>(), 1e-6) << n;
    EXPECT_LT((g_ours - g_theirs).abs().max().item<float>(), 1e-5) << n;
    EXPECT_GT(g_ours.abs().max().item<float>(), 1e-2);

    // bf16: float arithmetic inside, one rounding of the result (torch's bf16 kernel differs
    // by its own roundings), so the two agree to bf16 resolution.
    auto xb = x.detach().to(torch::kBFloat16).requires_grad_();
    auto ub = upstream.to(torch::kBFloat16);
    auto ours_b = row_softmax(xb);
    ASSERT_EQ(ours_b.scalar_type(), torch::kBFloat16);
    auto g_ours_b = torch::autograd::grad({(ours_b * ub).sum()}, {xb})[0];
    auto reference = torch::softmax(xb.detach().to(torch::kFloat32), -1);
    EXPECT_LT((ours_b.to(torch::kFloat32) - reference).abs().max().item<float>(), 4e-3) << n;
    auto g_reference = torch::autograd::grad({(torch::softmax(xb.to(torch::kFloat32), -1) * ub.to(torch::kFloat32)).sum()},
                                             {xb})[0];
    const float scale = g_reference.abs().max().item<float>();
    EXPECT_LT((g_ours_b.to(torch::kFloat32) - g_reference.to(torch::kFloat32)).abs().max().item<float>(),
              2e-2 * scale)
        << n;
  }
}

TEST(TrainNet, Bf16GeluFollowsTorchGeluAndItsGradient) {
  torch::manual_seed(13);
  // 5,000 elements: more than one chunk of the kernels and not a multiple of a vector width.
  auto x = (torch::randn({5, 1000}) * 3).to(torch::kBFloat16).requires_grad_();
  auto upstream = torch::randn({5, 1000}).to(torch::kBFloat16);
  auto ours = exact_gelu(x);
  ASSERT_EQ(ours.scalar_type(), torch::kBFloat16);
  auto g_ours = torch::autograd::grad({(ours.to(torch::kFloat32) * upstream.to(torch::kFloat32)).sum()}, {x})[0];
  auto xf = x.detach().to(torch::kFloat32).requires_grad_();
  auto reference = torch::gelu(xf);
  auto g_reference = torch::autograd::grad({(reference * upstream.to(torch::kFloat32)).sum()}, {xf})[0];
  // One bf16 rounding of each result (2^-8 relative), against the float function of the same inputs.
  EXPECT_LE(((ours.to(torch::kFloat32) - reference).abs() - reference.abs() * (1.0 / 256)).max().item<float>(), 1e-6);
  EXPECT_LE(((g_ours.to(torch::kFloat32) - g_reference).abs() - g_reference.abs() * (1.0 / 256)).max().item<float>(),
            1e-6);
  EXPECT_GT(g_reference.abs().max().item<float>(), 0.5);
  // float32 stays torch's own function.
  EXPECT_TRUE(torch::equal(exact_gelu(xf.detach()), torch::gelu(xf.detach())));
}

// softmax(q k^T / sqrt(hd)) v in float32 on the same (bf16) values, as [B, T, H, hd].
torch::Tensor float_attention(const torch::Tensor& packed) {
  auto p = packed.to(torch::kFloat32);
  auto q = p.select(2, 0).transpose(1, 2), k = p.select(2, 1).transpose(1, 2), v = p.select(2, 2).transpose(1, 2);
  auto w = torch::softmax(torch::matmul(q, k.transpose(-2, -1)) / std::sqrt(static_cast<double>(p.size(4))), -1);
  return torch::matmul(w, v).transpose(1, 2);
}

TEST(TrainNet, PackedBf16AttentionFollowsTheFloatAttentionAndItsGradient) {
  if (!packed_attention_fits(torch::empty({1, 32, 3, 1, 32}, torch::kBFloat16))) {
    GTEST_SKIP() << "no AVX512_BF16 kernels in this build or on this CPU";
  }
  torch::manual_seed(11);
  // tiny's and small's backbone heads (hd 32), small's world heads (hd 40: not a multiple of 16).
  for (const auto& [length, heads, head_dim] : {std::tuple{256, 2, 32}, std::tuple{64, 3, 40}}) {
    auto packed = torch::randn({2, length, 3, heads, head_dim}).to(torch::kBFloat16).requires_grad_();
    auto upstream = torch::randn({2, length, heads, head_dim}).to(torch::kBFloat16);
    auto ours = packed_attention(packed);
    ASSERT_EQ(ours.scalar_type(), torch::kBFloat16);
    ASSERT_EQ(ours.sizes().vec(), (std::vector<int64_t>{2, length, heads, head_dim}));
    auto g_ours = torch::autograd::grad({(ours.to(torch::kFloat32) * upstream.to(torch::kFloat32)).sum()}, {packed})[0];
    auto reference = float_attention(packed);
    auto g_reference = torch::autograd::grad({(reference * upstream.to(torch::kFloat32)).sum()}, {packed})[0];
    const float out_scale = reference.abs().max().item<float>();
    EXPECT_LT((ours.to(torch::kFloat32) - reference).abs().max().item<float>(), 2e-2 * out_scale) << head_dim;
    // q, k and v's gradients, each against its own magnitude.
    for (int part = 0; part < 3; ++part) {
      auto g = g_ours.select(2, part).to(torch::kFloat32), r = g_reference.select(2, part).to(torch::kFloat32);
      const float scale = r.abs().max().item<float>();
      EXPECT_GT(scale, 1e-3) << part;
      EXPECT_LT((g - r).abs().max().item<float>(), 3e-2 * scale) << head_dim << " part " << part;
      EXPECT_LT((g - r).norm().item<float>(), 1e-2 * r.norm().item<float>()) << head_dim << " part " << part;
    }
  }
}

TEST(TrainNet, LastPositionBlockEqualsTheFullBlockThere) {
  // The fast path's last backbone block computes position 255 alone; with gradients, too.
  const auto config = ModelConfig::tiny();
  torch::manual_seed(3);
  BackboneBlock block(config, 0.0);
  auto x = torch::randn({2, config.seq_len, config.d_model}, torch::requires_grad());
  auto full = block->forward(x).select(1, config.seq_len - 1);
  auto last = block->forward_last(x);
  ASSERT_EQ(last.sizes().vec(), (std::vector<int64_t>{2, 1, config.d_model}));
  EXPECT_LT((full - last.squeeze(1)).abs().max().item<float>(), 1e-5);
  auto g_full = torch::autograd::grad({full.sum()}, {x})[0];
  auto g_last = torch::autograd::grad({last.sum()}, {x})[0];
  EXPECT_LT((g_full - g_last).abs().max().item<float>(), 1e-5);
  EXPECT_GT(g_last.abs().max().item<float>(), 1e-3);
}

// Runs the same weights through the torch network and the Eigen engine.
void expect_parity(MapfWorldNet& net, const std::shared_ptr<const model::Weights>& weights, uint64_t seed) {
  torch::NoGradGuard no_grad;
  net->eval();
  const int n = 5;
  HostBatch host;
  assemble_batch(testing::random_rows(n, seed), host);
  auto batch = to_tensors(host);
  auto out = net->forward_joint(batch.tokens, batch.sre);

  model::Engine engine(weights, {.threads = 1});
  std::vector<float> fast(n * 5), hybrid_fast(n * 5), world(static_cast<size_t>(n) * 256 * 67);
  engine.fast(host.tokens, fast);
  engine.hybrid(host.tokens, host.sre, hybrid_fast, world);
  auto engine_fast = torch::from_blob(fast.data(), {n, 5});
  auto engine_hybrid_fast = torch::from_blob(hybrid_fast.data(), {n, 5});
  auto engine_world = torch::from_blob(world.data(), {n, 256, 67});
  const float fast_diff = (engine_fast - out.fast_logits).abs().max().item<float>();
  const float hybrid_diff = (engine_hybrid_fast - out.fast_logits).abs().max().item<float>();
  const float world_diff = (engine_world - out.world_logits).abs().max().item<float>();
  std::cout << "[ parity ] " << net->config().describe() << ": max |diff| fast " << fast_diff << ", world "
            << world_diff << "\n";
  EXPECT_LT(fast_diff, 1e-4);
  EXPECT_LT(hybrid_diff, 1e-4);
  EXPECT_LT(world_diff, 1e-4);
  // The logits must carry signal, or the comparison proves nothing.
  EXPECT_GT(out.world_logits.abs().max().item<float>(), 0.1);
  EXPECT_GT(out.fast_logits.std().item<float>(), 1e-4);
}

TEST(TrainNet, TorchAndEngineAgreeOnTrainerWeights) {
  for (const char* size : {"tiny", "small"}) {
    MapfWorldNet net(ModelConfig::preset(size));
    net->reset_gpt_init(7);
    auto weights = std::make_shared<const model::Weights>(to_weights(net));
    expect_parity(net, weights, 21);
  }
}

TEST(TrainNet, TorchAndEngineAgreeOnEngineWeights) {
  const auto config = ModelConfig::tiny();
  auto weights = std::make_shared<const model::Weights>(model::random_weights(config, 3));
  MapfWorldNet net(config);
  load_weights(net, *weights, "random_weights");
  expect_parity(net, weights, 22);
}

TEST(TrainNet, LoadRefusesAnotherConfiguration) {
  MapfWorldNet net(ModelConfig::tiny());
  auto other = ModelConfig::tiny();
  other.vocab = 68;
  try {
    load_weights(net, model::Weights(other), "other.mfw");
    FAIL() << "a mismatched vocabulary was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("other.mfw"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("vocab 68"), std::string::npos) << e.what();
  }
}

// A hand-made row: observer only, every field moving by a known step.
Row hand_made_row() {
  using namespace mapfw::tokens;
  Row row;
  row.obs.fill(kTokPad);
  row.next.fill(kTokPad);
  for (int p = 0; p < kWindowCells; ++p) {
    row.obs[p] = value_token(0);
    row.next[p] = value_token(1);
  }
  const auto set = [&](int offset, Token now, Token then) {
    row.obs[block_pos(0, offset)] = now;
    row.next[block_pos(0, offset)] = then;
  };
  set(kOffRelRow, value_token(0), value_token(1));  // moved down: delta +1
  set(kOffRelCol, value_token(0), value_token(0));
  set(kOffGoalRow, value_token(2), value_token(1));
  set(kOffGoalCol, value_token(-2), value_token(-2));
  for (int h = 0; h < kHistoryLen; ++h) set(kOffHistory + h, kTokNoAction, h == 4 ? action_token(2) : kTokNoAction);
  set(kOffGreedy, greedy_token(false, true, false, false), greedy_token(false, true, true, false));
  row.action = 2;
  return row;
}

TEST(TrainObjective, HandMadeRowGivesTheHandComputedLoss) {
  const Row row = hand_made_row();
  HostBatch host;
  assemble_batch(std::span<const Row>(&row, 1), host);
  auto batch = to_tensors(host);
  // Region sizes on this row: 121 cost-to-go, 2 position, 2 goal, 5 history, 1 greedy.
  const int expected_count[5] = {121, 2, 2, 5, 1};
  for (int r = 0; r < 5; ++r) EXPECT_EQ(batch.region.eq(r).sum().item<int64_t>(), expected_count[r]) << r;
  EXPECT_EQ(batch.target_logit[0][tokens::block_pos(0, 0)].item<int64_t>(), 3);  // delta +1 -> class 3

  // All-zero logits: every cross-entropy is log(size of its region's slice).
  NetOutput out{torch::zeros({1, 5}), torch::zeros({1, 256, 67})};
  const double ce[5] = {std::log(44.0), std::log(5.0), std::log(44.0), std::log(6.0), std::log(16.0)};
  const double paper = (121 * 0.5 * ce[0] + 2 * 0.5 * ce[1] + 2 * 0.5 * ce[2] + 5 * 1.0 * ce[3] + 1 * 1.0 * ce[4]) /
                       (121 * 0.5 + 2 * 0.5 + 2 * 0.5 + 5 * 1.0 + 1 * 1.0);
  const double release = 1.0 * ce[0] + 2.0 * ce[1] + 1.0 * ce[2] + 0.1 * ce[3] + 3.0 * ce[4];
  const auto paper_terms = Objective(tokens::kPaperWeighting)(out, batch);
  const auto release_terms = Objective(tokens::kReleaseWeighting)(out, batch);
  EXPECT_NEAR(paper_terms.fast.item<double>(), std::log(5.0), 1e-6);
  EXPECT_NEAR(paper_terms.slow.item<double>(), paper, 1e-5);
  EXPECT_NEAR(release_terms.slow.item<double>(), release, 1e-5);
  EXPECT_NEAR(paper_terms.total.item<double>(), std::log(5.0) + 0.5 * paper, 1e-5);
  EXPECT_NEAR(release_terms.total.item<double>(), std::log(5.0) + 0.5 * release, 1e-5);
  for (int r = 0; r < 5; ++r) EXPECT_NEAR(release_terms.region_ce[r].item<double>(), ce[r], 1e-5) << r;

  // Raising the correct greedy logit lowers only the greedy term, by the expected amount.
  auto world = torch::zeros({1, 256, 67});
  const int greedy_pos = tokens::block_pos(0, tokens::kOffGreedy);
  world[0][greedy_pos][batch.target_logit[0][greedy_pos].item<int64_t>()] = 2.0;
  const double greedy_ce = -std::log(std::exp(2.0) / (std::exp(2.0) + 15.0));
  const auto raised = Objective(tokens::kReleaseWeighting)(NetOutput{out.fast_logits, world}, batch);
  EXPECT_NEAR(raised.slow.item<double>(), release - 3.0 * ce[4] + 3.0 * greedy_ce, 1e-5);
}

TEST(TrainObjective, MatchesTheTokensReferenceFormula) {
  torch::manual_seed(5);
  HostBatch host;
  assemble_batch(testing::random_rows(6, 31), host);
  auto batch = to_tensors(host);
  NetOutput out{torch::randn({6, 5}), torch::randn({6, 256, 67}) * 3};
  for (const auto* weighting : {&tokens::kPaperWeighting, &tokens::kReleaseWeighting}) {
    Objective objective(*weighting);
    auto ce = objective.position_ce(out.world_logits, batch).contiguous();
    const double reference = tokens::slow_loss(std::span<const float>(ce.data_ptr<float>(), ce.numel()),
                                               host.region, *weighting);
    EXPECT_NEAR(objective(out, batch).slow.item<double>(), reference, 1e-4 * std::max(1.0, reference))
        << weighting->name;
  }
}

TEST(TrainObjective, IgnoredPositionsDoNotMatter) {
  HostBatch host;
  assemble_batch(testing::random_rows(2, 41), host);
  auto batch = to_tensors(host);
  auto world = torch::randn({2, 256, 67});
  Objective objective(tokens::kPaperWeighting);
  const double before = objective({torch::zeros({2, 5}), world}, batch).slow.item<double>();
  auto ignored = batch.region.eq(static_cast<int>(tokens::Region::Ignored)).unsqueeze(-1);
  auto changed = world + ignored.to(torch::kFloat32) * 50.0;
  EXPECT_NEAR(objective({torch::zeros({2, 5}), changed}, batch).slow.item<double>(), before, 1e-6);
}

}  // namespace
}  // namespace mapfw::train
