#include "mapfw/report/world_prediction.hpp"

#include <stdexcept>

#include "mapfw/model/policies.hpp"
#include "mapfw/model/prediction.hpp"
#include "mapfw/tokens/vocab.hpp"
#include "mapfw/tokens/world_targets.hpp"

namespace mapfw::report {

namespace {

class WorldPredictionProbe final : public StepProbe {
 public:
  explicit WorldPredictionProbe(const model::ModelPolicy& policy)
      : policy_(policy), thinking_(policy.spec().mode == model::Mode::Thinking) {}
  std::string label() const override { return "predicted next position (world model)"; }

  ProbeFrame observe(const Simulator& sim, const BatchPolicy& policy, const std::vector<Action>&) override {
    if (&policy != &policy_) throw std::logic_error("world prediction probe: observing another policy than its own");
    ProbeFrame frame;
    frame.cells.assign(static_cast<size_t>(sim.num_agents()), kNoCell);
    for (int a = 0; a < sim.num_agents(); ++a) {
      if (!sim.active(a)) continue;
      const std::span<const float> logits = policy_.last_world_logits(0, a);
      if (logits.empty()) continue;  // a step without the world head: no prediction
      ++frame.predictions;
      // Thinking acts on the observation it decoded (with +sample a sample, not the
      // argmax): show that one. Slow decodes only the neighbours' greedy bits, so its
      // own next action is read off the logits.
      frame.cells[a] = thinking_
                           ? cell_after_token(sim.grid(), sim.positions()[a],
                                              policy_.last_prediction(0, a)[tokens::kOwnLastActionPos])
                           : decode_predicted_next_cell(sim.grid(), sim.positions()[a], logits);
    }
    return frame;
  }

 private:
  const model::ModelPolicy& policy_;
  const bool thinking_;
};

}  // namespace

CellId decode_predicted_next_cell(const Grid& grid, CellId position, std::span<const float> world_logits) {
  using namespace mapfw::tokens;
  if (world_logits.size() != static_cast<size_t>(kSeqLen) * kVocabSize)
    throw std::invalid_argument("decode_predicted_next_cell: expected 256 x 67 world logits, got " +
                                std::to_string(world_logits.size()));
  const LogitSlice history = region_slice(Region::History);
  const int token = history.begin + model::pick(world_logits.subspan(static_cast<size_t>(kOwnLastActionPos) * kVocabSize +
                                                                        history.begin, history.size),
                                                nullptr);
  return cell_after_token(grid, position, token);
}

CellId cell_after_token(const Grid& grid, CellId position, int token) {
  using namespace mapfw::tokens;
  if (!is_action_token(static_cast<Token>(token))) return kNoCell;  // `n`: no action, never the newest token of o_{t+1}
  return grid.move(position, static_cast<Action>(token - kTokActionBase));  // kNoCell into an obstacle or off the map
}

std::unique_ptr<StepProbe> make_world_prediction_probe(const BatchPolicy& policy) {
  const auto* model_policy = dynamic_cast<const model::ModelPolicy*>(&policy);
  if (!model_policy || model_policy->spec().mode == model::Mode::Fast) return nullptr;
  return std::make_unique<WorldPredictionProbe>(*model_policy);
}

}  // namespace mapfw::report
