// Fast, Slow(H) and Thinking(H) over a batch of episodes (docs/model.md):
//   Fast:        every step: real observation -> fast head.
//   Slow(H):     cycle of H+1 steps. Phase 0 acts on the real observation; phases
//                1..H act on the real observation whose neighbours' greedy-bit
//                tokens are replaced by the world head's prediction from the
//                step before. The world head runs in phases 0..H-1 (its
//                prediction feeds the next step), so the cycle closes with one
//                plain fast step.
//   Thinking(H): cycle of H steps. Phase 0 acts on the real observation, phases
//                1..H-1 on the observation the world head predicted the step
//                before; the world head runs in phases 0..H-2.
//   +shield:     the actions of any mode go through one PIBT step in which every
//                agent tries its chosen action first, then the others by logit.
#include "mapfw/model/policies.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "mapfw/model/prediction.hpp"
#include "mapfw/tokens/sre.hpp"
#include "mapfw/tokens/vocab.hpp"

namespace mapfw::model {

namespace {
constexpr size_t kSeq = tokens::kSeqLen;
constexpr size_t kWorldRow = tokens::kSeqLen * tokens::kVocabSize;
constexpr int kActions = 5;

template <class T>
void grow(std::vector<T>& v, size_t n) {
  if (v.size() < n) v.resize(n);
}
}  // namespace

ModelPolicy::ModelPolicy(PolicySpec spec, std::shared_ptr<Network> network)
    : spec_(spec), network_(std::move(network)) {
  if (!network_) throw std::invalid_argument("model policy: no network");
  if (spec_.mode != Mode::Fast && spec_.horizon < 1)
    throw std::invalid_argument("model policy: horizon must be at least 1");
  if (spec_.needs_world_head() && !network_->has_world_head())
    throw std::invalid_argument(no_world_head_message(spec_.solver_name()));
}

int ModelPolicy::phase(int t) const {
  switch (spec_.mode) {
    case Mode::Fast: return 0;
    case Mode::Slow: return t % (spec_.horizon + 1);
    case Mode::Thinking: return t % spec_.horizon;
  }
  return 0;
}

bool ModelPolicy::needs_world(int ph) const {
  switch (spec_.mode) {
    case Mode::Fast: return false;
    case Mode::Slow: return ph < spec_.horizon;
    case Mode::Thinking: return ph < spec_.horizon - 1;
  }
  return false;
}

void ModelPolicy::reset(std::span<const Simulator* const> sims, std::span<const uint64_t> seeds) {
  if (sims.size() != seeds.size()) throw std::invalid_argument("model policy: one seed per episode expected");
  episodes_.clear();
  episodes_.reserve(sims.size());
  for (size_t i = 0; i < sims.size(); ++i) {
    const Simulator& sim = *sims[i];
    const auto distances = sim.distances_or_new();  // the encoder's and the shield's
    Episode e{tokens::ObservationEncoder(distances), Rng(seeds[i])};
    e.encoder.reset(sim);
    e.agents = sim.num_agents();
    e.start_t = sim.t();
    e.predicted.assign(static_cast<size_t>(e.agents) * kSeq, tokens::kTokPad);
    if (spec_.shield) e.shield = std::make_unique<solvers::PibtStepper>(sim, seeds[i], /*swap=*/false, distances);
    episodes_.push_back(std::move(e));
  }
}

void ModelPolicy::act(std::span<const Simulator* const> sims, std::span<const int> slots,
                      std::span<std::vector<Action>> actions) {
  // 1. Bring every encoder to its simulator's step; place each episode's rows.
  size_t world_rows = 0, fast_rows = 0;
  for (int slot : slots) {
    Episode& e = episodes_.at(slot);
    const Simulator& sim = *sims[slot];
    if (e.encoder.t() + 1 == sim.t() - e.start_t) e.encoder.step(sim);
    if (e.encoder.t() != sim.t() - e.start_t)
      throw std::logic_error("model policy: act() must be called at every step of episode " + std::to_string(slot));
    const int ph = phase(sim.t() - e.start_t);
    e.world = needs_world(ph);
    e.real_input = spec_.mode != Mode::Thinking || ph == 0 || !e.has_prediction;
    e.row = static_cast<int>(e.world ? world_rows : fast_rows);
    (e.world ? world_rows : fast_rows) += static_cast<size_t>(e.agents);
  }
  grow(world_tokens_, world_rows * kSeq);
  grow(sre_, world_rows * kSeq * tokens::kSreDims);
  grow(world_logits_, world_rows * kWorldRow);
  grow(world_actions_, world_rows * kActions);
  grow(fast_tokens_, fast_rows * kSeq);
  grow(fast_actions_, fast_rows * kActions);

  // 2. The observations the network acts on.
  for (int slot : slots) {
    Episode& e = episodes_[slot];
    const size_t n = static_cast<size_t>(e.agents) * kSeq;
    const std::span<uint8_t> in{(e.world ? world_tokens_ : fast_tokens_).data() + e.row * kSeq, n};
    if (e.real_input) {
      e.encoder.encode_all(in);
      if (spec_.mode == Mode::Slow && e.has_prediction)
        for (int i = 0; i < e.agents; ++i)
          inject_greedy(in.subspan(i * kSeq, kSeq), std::span<const uint8_t>(e.predicted).subspan(i * kSeq, kSeq));
    } else {
      std::copy(e.predicted.begin(), e.predicted.end(), in.begin());
    }
    if (e.world)
      for (int i = 0; i < e.agents; ++i)
        tokens::sre_features(in.subspan(i * kSeq, kSeq),
                             std::span<float>(sre_).subspan((e.row + i) * kSeq * tokens::kSreDims, kSeq * tokens::kSreDims),
                             network_->sre_convention());
  }

  // 3. One pass per kind of row.
  if (world_rows > 0)
    network_->hybrid(std::span<const uint8_t>(world_tokens_).first(world_rows * kSeq),
                     std::span<const float>(sre_).first(world_rows * kSeq * tokens::kSreDims),
                     std::span<float>(world_actions_).first(world_rows * kActions),
                     std::span<float>(world_logits_).first(world_rows * kWorldRow));
  if (fast_rows > 0)
    network_->fast(std::span<const uint8_t>(fast_tokens_).first(fast_rows * kSeq),
                   std::span<float>(fast_actions_).first(fast_rows * kActions));

  // 4. Actions, then the predictions the next step uses.
  for (size_t k = 0; k < slots.size(); ++k) {
    Episode& e = episodes_[slots[k]];
    Rng* rng = spec_.sample ? &e.rng : nullptr;
    const std::vector<float>& logits = e.world ? world_actions_ : fast_actions_;
    actions[k].resize(e.agents);
    for (int i = 0; i < e.agents; ++i)
      actions[k][i] = static_cast<Action>(
          pick(std::span<const float>(logits).subspan((e.row + i) * kActions, kActions), rng));
    if (e.shield) shield(e, *sims[slots[k]], std::span<const float>(logits).subspan(e.row * kActions, e.agents * kActions), actions[k]);
    if (e.world) {
      for (int i = 0; i < e.agents; ++i) {
        const std::span<const uint8_t> in{world_tokens_.data() + (e.row + i) * kSeq, kSeq};
        const std::span<const float> wl{world_logits_.data() + (e.row + i) * kWorldRow, kWorldRow};
        const std::span<uint8_t> out{e.predicted.data() + i * kSeq, kSeq};
        if (spec_.mode == Mode::Slow) {
          std::copy(in.begin(), in.end(), out.begin());  // keeps the slots' presence
          predict_greedy(wl, in, rng, out);
        } else {
          predict_observation(wl, in, rng, out);
        }
      }
    }
    e.has_prediction = e.world;
  }
}

void ModelPolicy::shield(Episode& e, const Simulator& sim, std::span<const float> logits, std::vector<Action>& actions) {
  // Preferences: the chosen action (argmax or sampled) first, the others in the
  // order of their logits. Without conflicts PIBT takes every chosen action.
  grow(shield_scores_, logits.size());
  const std::span<float> scores = std::span<float>(shield_scores_).first(logits.size());
  std::copy(logits.begin(), logits.end(), scores.begin());
  for (int i = 0; i < e.agents; ++i) {
    const std::span<float> s = scores.subspan(i * kActions, kActions);
    s[actions[i]] = *std::max_element(s.begin(), s.end()) + 1.0f;
  }
  e.shield->act(sim, actions, scores);
}

std::span<const uint8_t> ModelPolicy::last_input(int slot, int agent) const {
  const Episode& e = episodes_.at(slot);
  const auto& buffer = e.world ? world_tokens_ : fast_tokens_;
  return {buffer.data() + (static_cast<size_t>(e.row) + agent) * kSeq, kSeq};
}

std::span<const float> ModelPolicy::last_world_logits(int slot, int agent) const {
  const Episode& e = episodes_.at(slot);
  if (agent < 0 || agent >= e.agents) throw std::out_of_range("model policy: no agent " + std::to_string(agent));
  if (!e.world) return {};
  return {world_logits_.data() + (static_cast<size_t>(e.row) + agent) * kWorldRow, kWorldRow};
}

std::span<const uint8_t> ModelPolicy::last_prediction(int slot, int agent) const {
  const Episode& e = episodes_.at(slot);
  if (agent < 0 || agent >= e.agents) throw std::out_of_range("model policy: no agent " + std::to_string(agent));
  if (!e.world) return {};
  return {e.predicted.data() + static_cast<size_t>(agent) * kSeq, kSeq};
}

void SingleEpisodeModelPolicy::reset(const Simulator& sim, uint64_t seed) {
  const Simulator* sims[] = {&sim};
  const uint64_t seeds[] = {seed};
  batch_->reset(sims, seeds);
}

void SingleEpisodeModelPolicy::act(const Simulator& sim, std::vector<Action>& actions) {
  const Simulator* sims[] = {&sim};
  const int slots[] = {0};
  batch_->act(sims, slots, std::span<std::vector<Action>>(&actions, 1));
}

std::unique_ptr<ModelPolicy> make_model_batch_policy(const std::string& solver, std::shared_ptr<Network> network) {
  return std::make_unique<ModelPolicy>(PolicySpec::parse(solver), std::move(network));
}

std::unique_ptr<Policy> make_model_policy(const std::string& solver, std::shared_ptr<Network> network) {
  return std::make_unique<SingleEpisodeModelPolicy>(make_model_batch_policy(solver, std::move(network)));
}

}  // namespace mapfw::model
