// The one table of trainer options, with parsing for the CLI-library-free binary.
#include "mapfw/train/options.hpp"

#include <sstream>
#include <stdexcept>

#include "mapfw/core/comma_list.hpp"

namespace mapfw::train {

namespace {

std::string join_list(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& item : items) s += (s.empty() ? "" : ",") + item;
  return s;
}

template <class T>
T parse_number(const std::string& name, const std::string& text) {
  std::istringstream in(text);
  T value{};
  in >> value;
  if (in.fail() || !in.eof()) throw std::invalid_argument("--" + name + ": '" + text + "' is not a number");
  return value;
}

template <class T>
TrainOption number(const std::string& name, T& field, const std::string& help) {
  return {name, help, false, [name, &field](const std::string& v) { field = parse_number<T>(name, v); },
          [&field] {
            std::ostringstream s;
            s << field;
            return s.str();
          }};
}

TrainOption text(const std::string& name, std::string& field, const std::string& help) {
  return {name, help, false, [&field](const std::string& v) { field = v; }, [&field] { return field; }};
}

TrainOption list(const std::string& name, std::vector<std::string>& field, const std::string& help) {
  return {name, help, false,
          [name, &field](const std::string& v) {
            for (auto& item : split_comma_list(v, "--" + name)) field.push_back(item);
          },
          [&field] { return join_list(field); }};
}

TrainOption flag(const std::string& name, bool& field, const std::string& help) {
  return {name, help, true, [&field](const std::string&) { field = true; }, [&field] { return field ? "on" : "off"; }};
}

}  // namespace

std::vector<TrainOption> train_options(TrainConfig& c) {
  return {
      text("out", c.out_dir, "output folder: train.log, metrics.csv, last.ckpt, best.ckpt, best.mfw, model.mfw"),
      text("model", c.model_size, "network size: tiny | small | base"),
      text("init", c.init_weights, "start from this weight file (.mfw) instead of a fresh init"),
      number("dropout", c.dropout, "dropout while training"),
      list("shards", c.shards,
           "training rows: shard files, MAPF-World Arrow datasets (train.json, .arrow) or folders of either "
           "(comma-separated, repeatable)"),
      list("val-shards", c.val_shards, "held-out rows, as --shards; default: held-out maps from the stream"),
      number("stream-ratio", c.stream_ratio,
             "share of rows from the online expert stream (0..1); default 1 without --shards, else 0"),
      number("stream-threads", c.stream_threads, "expert-data threads for the stream; 0: every hardware thread"),
      text("stream-families", c.stream_families, "map families of the stream (random, mazes)"),
      text("stream-agents", c.stream_agents, "agent counts of the stream"),
      number("stream-episode-steps", c.stream_episode_steps, "episode length of streamed instances"),
      number("stream-expert-seconds", c.stream_expert_seconds, "LaCAM* time budget per streamed instance"),
      number("stream-shuffle-rows", c.stream_shuffle_rows, "pool the stream shuffles its rows in"),
      number("shuffle-rows", c.shard_shuffle_rows,
             "rows of --shards (and --val-shards) shuffled together, a window of whole blocks (at least one)"),
      number("wait-history", c.wait_history,
             "share of rows (observer alone, away from its goal, moving) whose newest history becomes waits"),
      number("history-dropout", c.history_dropout,
             "share of training rows whose own five history tokens become `n` (against copying the last move)"),
      number("val-rows", c.val_rows, "held-out rows; 0: eval-batches x micro-batch (at most every --val-shards row)"),
      number("lr", c.lr, "peak learning rate"),
      number("min-lr", c.min_lr, "learning rate at the end of the cosine"),
      number("warmup", c.warmup_steps, "linear warm-up steps"),
      number("steps", c.max_steps, "optimizer steps; 0 with --minutes: as many as fit"),
      number("decay-steps", c.decay_steps, "step where the cosine reaches min-lr; 0: --steps"),
      number("micro-batch", c.micro_batch, "rows per forward pass"),
      number("accumulation", c.accumulation, "micro-batches per optimizer step"),
      number("grad-clip", c.grad_clip, "global gradient-norm clip; 0: off"),
      number("weight-decay", c.weight_decay, "AdamW weight decay"),
      number("beta1", c.beta1, "AdamW beta1"),
      number("beta2", c.beta2, "AdamW beta2"),
      text("weighting", c.weighting, "slow-loss weighting: paper | release (default: the tokens layer's default)"),
      flag("resume", c.resume, "continue from <out>/last.ckpt (optimizer and data position included)"),
      flag("eval-only", c.eval_only,
           "evaluate the --init weights on the held-out rows and exit: no training, nothing written, no --out"),
      number("minutes", c.minutes, "wall-clock budget in minutes; 0: none"),
      text("device", c.device, "auto | cpu | cuda | cuda:N"),
      number("threads", c.threads, "torch threads on the CPU"),
      text("precision", c.precision,
           "auto (bf16 autocast on CUDA, fp32 on the CPU) | fp32 | bf16 (autocast on CUDA or the CPU)"),
      text("attention", c.attention,
           "own (bf16 on the CPU: the trainer's attention kernels, where no attention dropout runs) | torch"),
      number("seed", c.seed, "seed of the init, dropout, data order and stream"),
      number("log-every", c.log_every, "steps between progress lines"),
      number("eval-every", c.eval_every, "steps between validations"),
      number("eval-batches", c.eval_batches, "held-out micro-batches per validation"),
      number("checkpoint-every", c.checkpoint_every, "steps between checkpoints"),
  };
}

void parse_train_args(const std::vector<std::string>& args, TrainConfig& config) {
  auto options = train_options(config);
  for (size_t i = 0; i < args.size(); ++i) {
    std::string arg = args[i];
    if (arg.rfind("--", 0) != 0) throw std::invalid_argument("unexpected argument '" + arg + "'");
    std::string name = arg.substr(2), value;
    const bool inline_value = name.find('=') != std::string::npos;
    if (inline_value) {
      value = name.substr(name.find('=') + 1);
      name = name.substr(0, name.find('='));
    }
    const TrainOption* option = nullptr;
    for (const auto& o : options) {
      if (o.name == name) option = &o;
    }
    if (!option) throw std::invalid_argument("unknown option --" + name + " (see --help)");
    if (!option->flag && !inline_value) {
      if (i + 1 >= args.size()) throw std::invalid_argument("--" + name + " needs a value");
      value = args[++i];
    }
    option->set(value);
  }
  validate(config);
}

std::string train_usage(const std::string& program) {
  TrainConfig defaults;
  std::ostringstream out;
  out << "usage: " << program << " --out DIR [options]\n"
      << "Trains MAPF-World (fast + world heads) and writes the engine's weight file.\n"
      << "(" << program << " bench --help: the trainer's throughput benchmark.)\n\noptions:\n";
  for (const auto& o : train_options(defaults)) {
    std::string head = "  --" + o.name + (o.flag ? "" : " V");
    if (head.size() < 28) head.resize(28, ' ');
    out << head << o.help;
    const auto now = o.current();
    if (!o.flag && !now.empty()) out << " [" << now << "]";
    out << "\n";
  }
  return out.str();
}

void validate(const TrainConfig& c) {
  const auto require = [](bool ok, const std::string& message) {
    if (!ok) throw std::invalid_argument(message);
  };
  // What an evaluation reads too: the network, its batches and the held-out rows.
  require(c.model_size == "tiny" || c.model_size == "small" || c.model_size == "base",
          "--model must be tiny, small or base, not '" + c.model_size + "'");
  require(c.shard_shuffle_rows >= 1, "--shuffle-rows must be at least 1");
  require(c.micro_batch > 0, "--micro-batch must be positive");
  require(c.threads > 0, "--threads must be positive");
  require(c.eval_batches > 0 || c.val_rows > 0, "--eval-batches must be positive");
  require(c.weighting.empty() || c.weighting == "paper" || c.weighting == "release",
          "--weighting must be paper or release, not '" + c.weighting + "'");
  if (c.eval_only) {
    require(!c.init_weights.empty(), "--eval-only needs --init (the weights to evaluate)");
    require(!c.resume, "--eval-only and --resume exclude each other");
    return;
  }
  require(!c.out_dir.empty(), "--out is required");
  require(c.dropout >= 0 && c.dropout < 1, "--dropout must lie in [0, 1)");
  require(c.history_dropout >= 0 && c.history_dropout <= 1, "--history-dropout must lie in [0, 1]");
  require(c.wait_history >= 0 && c.wait_history <= 1, "--wait-history must lie in [0, 1]");
  require(c.stream_ratio <= 1, "--stream-ratio must lie in [0, 1]");
  require(c.stream_ratio < 0 || c.stream_ratio > 0 || !c.shards.empty(),
          "--stream-ratio 0 needs --shards (there would be no training rows)");
  require(c.accumulation > 0, "--accumulation must be positive");
  require(c.lr > 0 && c.min_lr >= 0 && c.min_lr <= c.lr, "--lr must be positive and --min-lr in [0, lr]");
  require(c.warmup_steps >= 0, "--warmup must not be negative");
  require(c.max_steps > 0 || c.minutes > 0, "--steps must be positive (or give --minutes)");
  require(c.minutes >= 0, "--minutes must not be negative");
  require(c.log_every > 0, "--log-every must be positive");
}

}  // namespace mapfw::train
