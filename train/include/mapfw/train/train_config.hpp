#pragma once
// Everything a training run is configured by (SPEC §5 defaults: the authors'
// release). Plain data, no libtorch, so the CLI can fill it without torch headers.
#include <cstdint>
#include <string>
#include <vector>

namespace mapfw::train {

struct TrainConfig {
  // ---- model
  std::string model_size = "small";  // tiny | small | base
  std::string init_weights;          // start from this weight file instead of a fresh init
  double dropout = 0.1;

  // ---- data (see docs/training.md)
  std::vector<std::string> shards;      // training shard files or folders of them
  std::vector<std::string> val_shards;  // held-out shards; empty: held-out maps from the stream
  double stream_ratio = -1;             // share of rows from the online expert stream; <0: 1 if no shards else 0
  int stream_threads = 0;               // expert-data threads; 0: every hardware thread
  std::string stream_families = "random,mazes";
  std::string stream_agents = "16,24,32";
  int stream_episode_steps = 128;
  double stream_expert_seconds = 1.0;   // LaCAM* time budget per instance
  int stream_shuffle_rows = 32768;      // rows of consecutive episodes are mixed in a pool this large
  int64_t shard_shuffle_rows = 262144;  // stored rows are shuffled in windows of blocks this large (shard_source.hpp)
  double wait_history = 0;              // share of lone moving rows given a history ending in waits (rows.hpp)
  double history_dropout = 0;           // share of training rows whose own history in o_t becomes `n` (rows.hpp)
  int val_rows = 0;                     // 0: eval_batches x micro_batch; at most the held-out shards' rows

  // ---- optimisation
  double lr = 6e-4;
  double min_lr = 6e-5;
  int64_t warmup_steps = 2000;
  int64_t max_steps = 30000;  // optimizer steps; 0 with `minutes`: fitted to the time budget
  int64_t decay_steps = 0;    // cosine reaches min_lr here; 0: max_steps
  int micro_batch = 256;
  int accumulation = 16;      // effective batch = micro_batch x accumulation
  double grad_clip = 1.0;
  double weight_decay = 0.1;
  double beta1 = 0.9, beta2 = 0.95;
  std::string weighting;      // slow-loss weighting: paper | release; empty: tokens::kDefaultWeighting

  // ---- run
  std::string out_dir;          // train.log, metrics.csv, last.ckpt, best.ckpt, model.mfw
  bool resume = false;          // continue from out_dir/last.ckpt
  bool eval_only = false;       // evaluate init_weights on the held-out rows; no training, nothing written
  double minutes = 0;           // wall-clock budget; 0: none
  std::string device = "auto";  // auto | cpu | cuda | cuda:N
  int threads = 1;              // torch intra-op threads on the CPU
  std::string precision = "auto";  // auto (bf16 autocast on CUDA, fp32 on the CPU) | fp32 | bf16
  std::string attention = "own";   // own: the bf16 CPU attention kernels where they apply | torch: libtorch's
  uint64_t seed = 1337;
  int64_t log_every = 10;
  int64_t eval_every = 500;
  int eval_batches = 40;
  int64_t checkpoint_every = 500;

  int64_t effective_batch() const { return static_cast<int64_t>(micro_batch) * accumulation; }
  // Held-out rows asked for: val_rows, else eval_batches micro-batches.
  int val_row_count() const { return val_rows > 0 ? val_rows : eval_batches * micro_batch; }
};

}  // namespace mapfw::train
