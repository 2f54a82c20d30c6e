#pragma once
// The MAPF-World trainer: AdamW, warm-up + cosine schedule, gradient clipping and
// accumulation, checkpoint + resume (optimizer state and data position included),
// validation loss and action accuracy, a progress line with samples/s, and export
// to the engine's weight file. The header keeps libtorch out (pimpl) so the CLI
// compiles without it.
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>

#include "mapfw/train/rows.hpp"
#include "mapfw/train/train_config.hpp"

namespace mapfw::train {

// Wall seconds of the parts of optimizer steps: reading rows and building the batch
// (data), forward pass with the loss (forward), backward pass (backward), gradient
// clipping and the AdamW update (optimizer).
struct PhaseSeconds {
  double data = 0, forward = 0, backward = 0, optimizer = 0;
  double total() const { return data + forward + backward + optimizer; }
  PhaseSeconds& operator+=(const PhaseSeconds& o) {
    data += o.data;
    forward += o.forward;
    backward += o.backward;
    optimizer += o.optimizer;
    return *this;
  }
  // "data 1.2% forward 35.0% backward 60.1% optimizer 3.7%"
  std::string shares() const;
};

struct StepStats {
  int64_t step = 0;  // optimizer steps done after this one
  double loss = 0, fast = 0, slow = 0;
  double lr = 0, grad_norm = 0;
  double action_accuracy = 0;
  double samples_per_second = 0;  // of this step, data wait included
  PhaseSeconds phases;
};

struct EvalStats {
  double loss = 0, fast = 0, slow = 0;
  double action_accuracy = 0, balanced_accuracy = 0;
  double region_ce[5] = {0, 0, 0, 0, 0};  // tokens::Region order
  int64_t rows = 0;
  // "loss L fast F slow S | action acc A balanced B | ce cost .. greedy .. | N held-out rows":
  // the figures of a train.log eval line.
  std::string describe() const;
};

struct TrainSummary {
  int64_t steps = 0;
  int64_t samples = 0;
  double last_loss = 0;
  EvalStats last_eval;
  double best_val_loss = 0;
  double samples_per_second = 0;  // over the whole run
  double seconds = 0;
  double cpu_seconds = 0;  // process CPU time (all threads, the stream's workers included)
  PhaseSeconds phases;     // of this process's steps
  std::string weights_path;
  std::string device;
};

// The learning rate at optimizer step `step` (0-based): linear warm-up to `lr`,
// cosine decay to `min_lr` at `decay_steps`, then flat.
double learning_rate(const TrainConfig& config, int64_t step, int64_t decay_steps);

class Trainer {
 public:
  // `train_rows` supplies training rows (may be null with config.eval_only: then only
  // evaluate() runs); `val_rows`, if given, a held-out set whose first `val_rows` rows
  // (config) are cached once. `log` receives progress lines.
  Trainer(const TrainConfig& config, std::unique_ptr<RowSource> train_rows, std::unique_ptr<RowSource> val_rows,
          std::ostream* log);
  ~Trainer();
  Trainer(const Trainer&) = delete;
  Trainer& operator=(const Trainer&) = delete;

  // One optimizer step over config.accumulation micro-batches.
  StepStats step();
  // Loss and accuracy over the cached held-out rows (eval mode, no dropout).
  EvalStats evaluate();
  // Training loss of the next micro-batch without changing any state (tests: resume).
  double peek_loss();

  void save_checkpoint(const std::string& path);
  void load_checkpoint(const std::string& path);
  // Writes the engine's weight file; returns its FNV-1a checksum (model::Weights::checksum).
  std::string export_weights(const std::string& path);

  int64_t steps_done() const;
  // Phase times summed over the steps this object ran.
  PhaseSeconds phase_seconds() const;
  int64_t samples_seen() const;
  std::string device_name() const;

  // The whole run: steps until max_steps or the time budget, evaluation and
  // checkpoints on schedule, then the final export (out_dir/model.mfw).
  TrainSummary run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Builds the row sources from the config (shards, online stream, their mix) and runs;
// with config.eval_only, evaluates the init weights on the held-out rows instead.
TrainSummary run_training(const TrainConfig& config, std::ostream& log);

}  // namespace mapfw::train
