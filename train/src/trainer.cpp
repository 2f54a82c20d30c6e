// The training loop (SPEC §5): AdamW, warm-up + cosine, clipping, accumulation,
// checkpoint + resume, validation, progress lines, export to the engine's file.
#include "mapfw/train/trainer.hpp"

#include <ATen/autocast_mode.h>
#include <torch/torch.h>
#include <torch/version.h>

#include <dlfcn.h>
#include <malloc.h>

#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>

#include "mapfw/core/atomic_file.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/model/engine.hpp"
#include "mapfw/model/weights.hpp"
#include "mapfw/tokens/sre.hpp"
#include "mapfw/train/host_batch.hpp"
#include "mapfw/train/net.hpp"
#include "mapfw/train/objective.hpp"
#include "mapfw/train/run_files.hpp"
#include "mapfw/train/weight_transfer.hpp"

namespace mapfw::train {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kCheckpointFormat = "mapfw-train-checkpoint-1";
// The seed of --history-dropout's row choice: rows are chosen by their position in the run
// alone (not by --seed), so a checkpoint resumed under any configuration drops the same rows.
constexpr uint64_t kHistoryDropoutSeed = 0x68697374;
constexpr uint64_t kWaitHistorySeed = 0x77616974;  // --wait-history's row choice, the same way

// CPU training allocates the same large activations every step. glibc hands blocks above
// its mmap threshold straight back to the kernel, so each step page-faults them in again
// (measured: a third of the time in the kernel on a VM). Keeping them in the heap, and
// giving OpenBLAS (not governed by torch::set_num_threads) the same thread count, removes
// that and the spinning BLAS threads. The mmap threshold cannot be raised above 32 MiB, and
// one attention matrix of `tiny` at micro-batch 32 is already 33.5 MiB (64 joint rows x 2
// heads x 256 x 256 floats), so mmap is switched off altogether (M_MMAP_MAX 0).
//
// ATen's own kernels (softmax and its backward, elementwise operators) exist for AVX2 and
// AVX512, but libtorch 1.13 uses the AVX512 ones only when ATEN_CPU_CAPABILITY asks for them
// (an opt-in since some Intel parts clock down under AVX512). Measured on the Zen 5 development
// machine (docs/training.md, "Measured speed"), they are faster, so the trainer asks for them
// where the CPU has the AVX512 subsets ATen's build needs, unless the variable is already set.
// ATen reads it once, at its first kernel dispatch: the trainer's constructor is early enough.
void prefer_avx512_kernels() {
#if defined(__x86_64__) && defined(__GNUC__)
  if (std::getenv("ATEN_CPU_CAPABILITY") != nullptr) return;
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") &&
      __builtin_cpu_supports("avx512dq")) {
    setenv("ATEN_CPU_CAPABILITY", "avx512", 0);
  }
#endif
}

void tune_cpu_runtime(int threads) {
  prefer_avx512_kernels();
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's maximum
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 256 << 20);
  using SetThreads = void (*)(int);
  if (auto set = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) set(threads);
}

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

torch::Device choose_device(const std::string& name) {
  if (name == "auto") return torch::cuda::is_available() ? torch::Device(torch::kCUDA) : torch::Device(torch::kCPU);
  torch::Device device(name);  // throws on a malformed name
  if (device.is_cuda() && !torch::cuda::is_available()) {
    throw std::runtime_error("device " + name + " requested but this libtorch sees no CUDA device");
  }
  return device;
}

// bf16 autocast for the forward pass on CUDA (thread-local switch; the API moved in PyTorch 2.4).
void set_cuda_autocast(bool on) {
#if defined(MAPFW_TRAIN_AUTOCAST)
#if TORCH_VERSION_MAJOR > 2 || (TORCH_VERSION_MAJOR == 2 && TORCH_VERSION_MINOR >= 4)
  at::autocast::set_autocast_dtype(at::kCUDA, at::kBFloat16);
  at::autocast::set_autocast_enabled(at::kCUDA, on);
#else
  at::autocast::set_autocast_gpu_dtype(at::kBFloat16);
  at::autocast::set_enabled(on);
#endif
  if (!on) at::autocast::clear_cache();
#else
  if (on) throw std::runtime_error("this build has no bf16 autocast (MAPFW_TRAIN_AUTOCAST off); use --precision fp32");
#endif
}

// bf16 autocast on the CPU: matrix products (Linear, attention) in bf16 through oneDNN, which
// uses AVX512_BF16 dot products where the CPU has them; norms, softmax inputs of the loss and
// the loss itself stay float32 (net.cpp, objective.cpp), the weights and AdamW state float32.
void set_cpu_autocast(bool on) {
#if TORCH_VERSION_MAJOR > 2 || (TORCH_VERSION_MAJOR == 2 && TORCH_VERSION_MINOR >= 4)
  at::autocast::set_autocast_dtype(at::kCPU, at::kBFloat16);
  at::autocast::set_autocast_enabled(at::kCPU, on);
#else
  at::autocast::set_autocast_cpu_dtype(at::kBFloat16);
  at::autocast::set_cpu_enabled(on);
#endif
  if (!on) at::autocast::clear_cache();
}

// Whether this CPU has native bf16 dot products (else oneDNN emulates them, slower than fp32).
bool cpu_has_native_bf16() {
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 11
  return __builtin_cpu_supports("avx512bf16");
#else
  return false;
#endif
}

DeviceBatch to_device(const HostBatch& b, torch::Device device) {
  const int64_t n = b.rows, T = tokens::kSeqLen;
  auto u8 = torch::TensorOptions().dtype(torch::kUInt8);
  DeviceBatch d;
  // from_blob does not copy: clone on the CPU path so the batch owns its memory.
  auto put = [&](torch::Tensor t) { return device.is_cpu() ? t.clone() : t.to(device, /*non_blocking=*/false); };
  d.tokens = put(torch::from_blob(const_cast<uint8_t*>(b.tokens.data()), {n, T}, u8)).to(torch::kLong);
  d.sre = put(torch::from_blob(const_cast<float*>(b.sre.data()), {n, T, tokens::kSreDims}, torch::kFloat32));
  d.action = put(torch::from_blob(const_cast<uint8_t*>(b.action.data()), {n}, u8)).to(torch::kLong);
  d.target_logit = put(torch::from_blob(const_cast<int16_t*>(b.target_logit.data()), {n, T}, torch::kInt16))
                       .to(torch::kLong);
  d.region = put(torch::from_blob(const_cast<uint8_t*>(b.region.data()), {n, T}, u8)).to(torch::kLong);
  return d;
}

std::string fmt(double v, int precision = 4) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << v;
  return s.str();
}

std::string clock_text(double seconds) {
  const auto s = static_cast<int64_t>(seconds);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02lld:%02lld:%02lld", static_cast<long long>(s / 3600),
                static_cast<long long>(s / 60 % 60), static_cast<long long>(s % 60));
  return buf;
}

}  // namespace

std::string EvalStats::describe() const {
  return "loss " + fmt(loss) + " fast " + fmt(fast) + " slow " + fmt(slow) + " | action acc " + fmt(action_accuracy, 3) +
         " balanced " + fmt(balanced_accuracy, 3) + " | ce cost " + fmt(region_ce[0], 3) + " pos " +
         fmt(region_ce[1], 3) + " goal " + fmt(region_ce[2], 3) + " hist " + fmt(region_ce[3], 3) + " greedy " +
         fmt(region_ce[4], 3) + " | " + std::to_string(rows) + " held-out rows";
}

std::string PhaseSeconds::shares() const {
  const double t = std::max(1e-12, total());
  return "data " + fmt(100 * data / t, 1) + "% forward " + fmt(100 * forward / t, 1) + "% backward " +
         fmt(100 * backward / t, 1) + "% optimizer " + fmt(100 * optimizer / t, 1) + "%";
}

double learning_rate(const TrainConfig& c, int64_t step, int64_t decay_steps) {
  if (c.warmup_steps > 0 && step < c.warmup_steps) return c.lr * static_cast<double>(step + 1) / c.warmup_steps;
  if (step >= decay_steps) return c.min_lr;
  const double progress =
      static_cast<double>(step - c.warmup_steps) / std::max<int64_t>(1, decay_steps - c.warmup_steps);
  return c.min_lr + 0.5 * (1.0 + std::cos(M_PI * progress)) * (c.lr - c.min_lr);
}

struct Trainer::Impl {
  TrainConfig cfg;
  torch::Device device;
  bool autocast = false;      // bf16 autocast on CUDA
  bool cpu_autocast = false;  // bf16 autocast on the CPU
  MapfWorldNet net{nullptr};
  std::unique_ptr<torch::optim::AdamW> optimizer;
  std::unique_ptr<Objective> objective;
  std::unique_ptr<RowSource> train_rows;
  std::vector<HostBatch> val_batches;
  std::ostream* log = nullptr;
  std::ofstream log_file, metrics;
  // A resumed run opens train.log and metrics.csv only once run() has read the checkpoint and
  // cut them back to its step; lines said before that wait here.
  bool files_pending = false;
  std::vector<std::string> pending_lines;

  int64_t step = 0, samples = 0;
  int64_t max_steps = 0, decay_steps = 0, warmup_steps = 0;
  double best_val = std::numeric_limits<double>::infinity();
  double flops_per_sample = 0;  // forward + backward (3x forward) of both paths
  PhaseSeconds phases;          // summed over the steps of this process
  std::vector<Row> rows;
  HostBatch host;

  Impl(const TrainConfig& c, torch::Device d) : cfg(c), device(d) {}

  void say(const std::string& line) {
    if (log) *log << line << std::endl;
    if (files_pending) pending_lines.push_back(line);
    if (log_file.is_open()) log_file << line << std::endl;
  }

  // train.log and metrics.csv of cfg.out_dir, opened for appending (the header on a fresh
  // metrics.csv), with the lines said so far.
  void open_run_files() {
    const fs::path dir(cfg.out_dir);
    log_file.open(dir / "train.log", std::ios::app);
    for (const auto& line : pending_lines) log_file << line << '\n';
    log_file.flush();
    pending_lines.clear();
    files_pending = false;
    const auto metrics_path = dir / "metrics.csv";
    const bool fresh = !fs::exists(metrics_path);
    metrics.open(metrics_path, std::ios::app);
    if (fresh) {
      metrics << "step,samples,seconds,loss,fast,slow,lr,grad_norm,samples_per_s,val_loss,val_fast,val_slow,"
                 "val_acc,val_balanced_acc\n";
    }
  }

  DeviceBatch next_batch() {
    if (!train_rows) throw std::logic_error("an --eval-only trainer has no training rows to step on");
    rows.resize(cfg.micro_batch);
    train_rows->next(rows);
    add_wait_history(rows, cfg.wait_history, kWaitHistorySeed, static_cast<uint64_t>(samples));
    drop_own_history(rows, cfg.history_dropout, kHistoryDropoutSeed, static_cast<uint64_t>(samples));
    assemble_batch(rows, host, train_rows->describe());
    samples += cfg.micro_batch;
    return to_device(host, device);
  }

  LossTerms forward(const DeviceBatch& batch) {
    if (autocast) set_cuda_autocast(true);
    if (cpu_autocast) set_cpu_autocast(true);
    auto out = net->forward_joint(batch.tokens, batch.sre);
    if (cpu_autocast) set_cpu_autocast(false);
    if (autocast) set_cuda_autocast(false);
    return (*objective)(out, batch);
  }

  void set_lr(double lr) {
    for (auto& group : optimizer->param_groups()) static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
  }
};

Trainer::Trainer(const TrainConfig& config, std::unique_ptr<RowSource> train_rows, std::unique_ptr<RowSource> val_rows,
                 std::ostream* log)
    : impl_(std::make_unique<Impl>(config, choose_device(config.device))) {
  auto& m = *impl_;
  m.log = log;
  m.train_rows = std::move(train_rows);
  if (!m.train_rows && !config.eval_only) throw std::invalid_argument("the trainer needs a source of training rows");
  if (config.micro_batch <= 0 || config.accumulation <= 0) throw std::invalid_argument("batch sizes must be positive");
  if (m.device.is_cpu()) {
    torch::set_num_threads(std::max(1, config.threads));
    tune_cpu_runtime(std::max(1, config.threads));
  }
  const std::string& precision = config.precision;
  if (precision != "auto" && precision != "fp32" && precision != "bf16") {
    throw std::invalid_argument("precision must be auto, fp32 or bf16, not '" + precision + "'");
  }
  m.autocast = m.device.is_cuda() && precision != "fp32";
#if !defined(MAPFW_TRAIN_AUTOCAST)
  if (precision == "auto") m.autocast = false;
#endif
  m.cpu_autocast = m.device.is_cpu() && precision == "bf16";
  if (config.attention != "own" && config.attention != "torch") {
    throw std::invalid_argument("attention must be own or torch, not '" + config.attention + "'");
  }
  if (m.device.is_cuda()) {
    // TF32 matrix products where bf16 is off: same range as fp32, much faster on Ampere and later.
    at::globalContext().setAllowTF32CuBLAS(true);
    at::globalContext().setAllowTF32CuDNN(true);
  }

  torch::manual_seed(config.seed);
  const auto model_config = model::ModelConfig::preset(config.model_size);
  m.net = MapfWorldNet(model_config, config.dropout);
  m.net->reset_gpt_init(config.seed);
  if (!config.init_weights.empty()) load_weights(m.net, model::read_weights(config.init_weights), config.init_weights);
  m.net->set_own_attention(config.attention == "own");
  m.net->to(m.device);
  m.net->train();
  m.optimizer = std::make_unique<torch::optim::AdamW>(
      m.net->parameters(), torch::optim::AdamWOptions(config.lr)
                               .betas({config.beta1, config.beta2})
                               .weight_decay(config.weight_decay));
  const auto& weighting = config.weighting.empty() ? tokens::kDefaultWeighting : tokens::weighting_by_name(config.weighting);
  m.objective = std::make_unique<Objective>(weighting, m.device);
  m.flops_per_sample = 3.0 * (model::Engine::fast_flops(model_config) + model::Engine::world_flops(model_config));

  m.max_steps = config.max_steps;
  m.decay_steps = config.decay_steps > 0 ? config.decay_steps : config.max_steps;
  m.warmup_steps = config.warmup_steps;

  if (!config.out_dir.empty()) {
    fs::create_directories(config.out_dir);
    // Resuming: run() reads the checkpoint once, cuts the files back to its step (a run killed
    // after it, a half-written last row) and opens them then.
    m.files_pending = config.resume && fs::exists(fs::path(config.out_dir) / "last.ckpt");
    if (!m.files_pending) m.open_run_files();
  }

  if (val_rows) {
    const int total = config.val_row_count();
    std::vector<Row> rows(static_cast<size_t>(total));
    val_rows->next(rows);
    for (int begin = 0; begin < total; begin += config.micro_batch) {
      const int n = std::min(config.micro_batch, total - begin);
      HostBatch b;
      assemble_batch(std::span<const Row>(rows).subspan(begin, n), b, val_rows->describe());
      m.val_batches.push_back(std::move(b));
    }
  }

  const auto count = count_parameters(m.net);
  m.say("mapfw train: model " + config.model_size + " (" + model_config.describe() + "), " +
        std::to_string(count.total) + " parameters (fast path " + std::to_string(count.fast_path) + "), device " +
        device_name() + (m.autocast || m.cpu_autocast ? " bf16 autocast" : " fp32") + ", weighting " +
        std::string(weighting.name));
  if (m.cpu_autocast && !cpu_has_native_bf16()) {
    m.say("mapfw train: warning: this CPU has no AVX512_BF16; bf16 matrix products are emulated and likely "
          "slower than --precision fp32");
  }
  m.say("mapfw train: data " + (m.train_rows ? m.train_rows->describe() : std::string("none (--eval-only)")) +
        (val_rows ? "; validation " + val_rows->describe() : "") +
        "; effective batch " + std::to_string(config.effective_batch()) + " (" + std::to_string(config.micro_batch) +
        " x " + std::to_string(config.accumulation) + ")");
}

Trainer::~Trainer() = default;

int64_t Trainer::steps_done() const { return impl_->step; }
int64_t Trainer::samples_seen() const { return impl_->samples; }
PhaseSeconds Trainer::phase_seconds() const { return impl_->phases; }
std::string Trainer::device_name() const {
  return impl_->device.is_cuda() ? "cuda:" + std::to_string(std::max<int>(0, impl_->device.index())) : "cpu";
}

StepStats Trainer::step() {
  auto& m = *impl_;
  const auto t0 = Clock::now();
  const double lr = learning_rate(m.cfg, m.step, std::max<int64_t>(m.decay_steps, 1));
  m.set_lr(lr);
  m.net->train();
  m.optimizer->zero_grad();
  StepStats stats;
  double correct = 0;
  // Phase times: on the CPU every torch call is synchronous, so the wall clock between them
  // is the phase's time; on CUDA kernels run asynchronously and the split is only indicative.
  auto mark = Clock::now();
  const auto lap = [&mark](double& phase) {
    const auto now = Clock::now();
    phase += std::chrono::duration<double>(now - mark).count();
    mark = now;
  };
  for (int micro = 0; micro < m.cfg.accumulation; ++micro) {
    auto batch = m.next_batch();
    lap(stats.phases.data);
    auto terms = m.forward(batch);
    stats.loss += terms.total.item<double>() / m.cfg.accumulation;
    lap(stats.phases.forward);
    (terms.total / m.cfg.accumulation).backward();
    lap(stats.phases.backward);
    stats.fast += terms.fast.item<double>() / m.cfg.accumulation;
    stats.slow += terms.slow.item<double>() / m.cfg.accumulation;
    correct += terms.correct.item<double>();
  }
  if (m.autocast) at::autocast::clear_cache();
  stats.grad_norm = m.cfg.grad_clip > 0 ? torch::nn::utils::clip_grad_norm_(m.net->parameters(), m.cfg.grad_clip)
                                        : 0.0;
  m.optimizer->step();
  lap(stats.phases.optimizer);
  m.phases += stats.phases;
  ++m.step;
  stats.step = m.step;
  stats.lr = lr;
  stats.action_accuracy = correct / static_cast<double>(m.cfg.effective_batch());
  stats.samples_per_second = m.cfg.effective_batch() / std::max(1e-9, seconds_since(t0));
  return stats;
}

double Trainer::peek_loss() {
  auto& m = *impl_;
  torch::NoGradGuard no_grad;
  const int64_t samples = m.samples;
  m.net->eval();
  auto batch = m.next_batch();
  const double loss = m.forward(batch).total.item<double>();
  m.train_rows->restart_at(samples);  // put the batch back
  m.samples = samples;
  m.net->train();
  return loss;
}

EvalStats Trainer::evaluate() {
  auto& m = *impl_;
  EvalStats e;
  if (m.val_batches.empty()) return e;
  torch::NoGradGuard no_grad;
  m.net->eval();
  double region_rows[5] = {0, 0, 0, 0, 0};
  auto confusion = torch::zeros({5, 5}, torch::kLong);
  for (const auto& host : m.val_batches) {
    auto batch = to_device(host, m.device);
    auto terms = m.forward(batch);
    // Forward again for the argmax actions: cheap next to the world path, and keeps LossTerms small.
    auto predicted = m.net->forward_fast(batch.tokens).argmax(-1).to(torch::kCPU);
    auto truth = batch.action.to(torch::kCPU);
    confusion.view({-1}).index_add_(0, truth * 5 + predicted, torch::ones_like(truth));
    const double n = static_cast<double>(host.rows);
    e.loss += terms.total.item<double>() * n;
    e.fast += terms.fast.item<double>() * n;
    e.slow += terms.slow.item<double>() * n;
    for (int r = 0; r < 5; ++r) {
      e.region_ce[r] += terms.region_ce[r].item<double>() * n;
      region_rows[r] += n;
    }
    e.rows += host.rows;
  }
  const double n = static_cast<double>(e.rows);
  e.loss /= n;
  e.fast /= n;
  e.slow /= n;
  for (int r = 0; r < 5; ++r) e.region_ce[r] /= std::max(1.0, region_rows[r]);
  auto diag = confusion.diagonal().to(torch::kDouble);
  auto per_class = confusion.sum(1).to(torch::kDouble);
  e.action_accuracy = diag.sum().item<double>() / n;
  auto present = per_class.gt(0);
  e.balanced_accuracy = (diag.masked_select(present) / per_class.masked_select(present)).mean().item<double>();
  m.net->train();
  return e;
}

void Trainer::save_checkpoint(const std::string& path) {
  auto& m = *impl_;
  torch::serialize::OutputArchive archive;
  archive.write("format", c10::IValue(std::string(kCheckpointFormat)));
  archive.write("model_size", c10::IValue(m.cfg.model_size));
  archive.write("model_config", c10::IValue(m.net->config().describe()));
  archive.write("step", c10::IValue(m.step));
  archive.write("samples", c10::IValue(m.samples));
  archive.write("max_steps", c10::IValue(m.max_steps));
  archive.write("decay_steps", c10::IValue(m.decay_steps));
  archive.write("warmup_steps", c10::IValue(m.warmup_steps));
  archive.write("best_val", c10::IValue(m.best_val));
  {
    auto generator = at::detail::getDefaultCPUGenerator();
    std::lock_guard<std::mutex> lock(generator.mutex());
    archive.write("cpu_rng", generator.get_state(), /*is_buffer=*/true);
  }
  torch::serialize::OutputArchive model_archive, optimizer_archive;
  m.net->save(model_archive);
  m.optimizer->save(optimizer_archive);
  archive.write("model", model_archive);
  archive.write("optimizer", optimizer_archive);
  // Atomic: a crash or full disk leaves the previous checkpoint intact and no temporary file.
  AtomicFile out(path);
  archive.save_to(out.temp_path().string());
  out.commit();
}

void Trainer::load_checkpoint(const std::string& path) {
  auto& m = *impl_;
  if (!fs::exists(path)) throw InputError(path, 0, "no such checkpoint");
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path, m.device);
  } catch (const c10::Error& e) {
    throw InputError(path, 0, std::string("not a readable checkpoint: ") + e.what_without_backtrace());
  }
  c10::IValue value;
  if (!archive.try_read("format", value) || !value.isString() || value.toStringRef() != kCheckpointFormat) {
    throw InputError(path, 0, std::string("format: not a ") + kCheckpointFormat + " file");
  }
  archive.read("model_config", value);
  if (value.toStringRef() != m.net->config().describe()) {
    throw InputError(path, 0, "model_config: the checkpoint is " + value.toStringRef() + ", this run is " +
                                  m.net->config().describe());
  }
  auto read_int = [&](const char* key) {
    archive.read(key, value);
    return value.toInt();
  };
  m.step = read_int("step");
  m.samples = read_int("samples");
  const int64_t max_steps = read_int("max_steps"), decay_steps = read_int("decay_steps");
  const int64_t warmup_steps = read_int("warmup_steps");
  if (m.cfg.max_steps <= 0) {
    // A schedule fitted to a time budget is kept; one given as --steps comes from the command line,
    // so that a finished run can be extended.
    m.max_steps = max_steps;
    m.decay_steps = decay_steps;
    m.warmup_steps = warmup_steps;
    m.cfg.warmup_steps = warmup_steps;
  }
  archive.read("best_val", value);
  m.best_val = value.toDouble();
  torch::Tensor rng;
  archive.read("cpu_rng", rng, /*is_buffer=*/true);
  {
    auto generator = at::detail::getDefaultCPUGenerator();
    std::lock_guard<std::mutex> lock(generator.mutex());
    generator.set_state(rng.to(torch::kCPU));
  }
  torch::serialize::InputArchive model_archive, optimizer_archive;
  archive.read("model", model_archive);
  archive.read("optimizer", optimizer_archive);
  m.net->load(model_archive);
  m.optimizer->load(optimizer_archive);
  m.train_rows->restart_at(static_cast<uint64_t>(m.samples));
}

std::string Trainer::export_weights(const std::string& path) {
  auto& m = *impl_;
  std::ostringstream meta;
  meta << "{\"trainer\":\"mapfw-train\",\"model_size\":\"" << m.cfg.model_size << "\",\"steps\":" << m.step
       << ",\"samples\":" << m.samples << ",\"weighting\":\"" << m.objective->weighting().name
       << "\",\"best_val_loss\":" << (std::isfinite(m.best_val) ? fmt(m.best_val, 6) : "null") << ",\"seed\":"
       << m.cfg.seed << "}";
  auto weights = to_weights(m.net, meta.str());
  return model::write_weights(path, weights);
}

TrainSummary Trainer::run() {
  auto& m = *impl_;
  const auto t0 = Clock::now();
  const std::clock_t cpu0 = std::clock();
  const fs::path out = m.cfg.out_dir.empty() ? fs::path(".") : fs::path(m.cfg.out_dir);
  const fs::path last = out / "last.ckpt", best = out / "best.ckpt";
  if (m.cfg.resume) {
    if (!fs::exists(last)) throw InputError(last.string(), 0, "--resume given but there is no checkpoint to resume from");
    load_checkpoint(last.string());
    if (m.files_pending) {
      trim_metrics_to_step(out / "metrics.csv", m.step);
      trim_log_to_step(out / "train.log", m.step);
      m.open_run_files();
    }
    m.say("mapfw train: resumed " + last.string() + " at step " + std::to_string(m.step) + ", " +
          std::to_string(m.samples) + " samples");
  }
  const double budget = m.cfg.minutes * 60.0;
  const bool fit_to_budget = budget > 0 && m.max_steps <= 0;
  if (!fit_to_budget && m.max_steps <= 0) throw std::invalid_argument("max_steps must be positive (or give --minutes)");
  constexpr int64_t kCalibrationSteps = 5;

  TrainSummary summary;
  summary.device = device_name();
  auto window_start = Clock::now();
  int64_t window_samples = 0, start_samples = m.samples, calibration_start = m.step + 1;
  Clock::time_point calibration_t0 = t0;
  StepStats stats;
  EvalStats eval;
  bool have_eval = false;
  int64_t eval_step = -1;
  while (true) {
    if (fit_to_budget && m.max_steps <= 0 && m.step == calibration_start + kCalibrationSteps) {
      // Steps that fit the time budget, measured on the steps so far (the first one, with its
      // warm-up allocations, is left out); the schedule then runs over them.
      const double per_step = seconds_since(calibration_t0) / kCalibrationSteps;
      const double left = budget - seconds_since(t0) - 30.0;  // room for the last evaluation and export
      m.max_steps = m.step + std::max<int64_t>(1, static_cast<int64_t>(left / per_step));
      m.decay_steps = m.max_steps;
      m.warmup_steps = std::min<int64_t>(m.cfg.warmup_steps, std::max<int64_t>(1, m.max_steps / 10));
      m.cfg.warmup_steps = m.warmup_steps;
      m.say("mapfw train: " + fmt(per_step, 3) + " s/step, fitting " + std::to_string(m.max_steps) +
            " steps to the " + fmt(m.cfg.minutes, 1) + "-minute budget (warm-up " + std::to_string(m.warmup_steps) +
            ")");
    }
    if (m.max_steps > 0 && m.step >= m.max_steps) break;
    if (budget > 0 && seconds_since(t0) > budget - 20.0) {
      m.say("mapfw train: time budget reached at step " + std::to_string(m.step));
      break;
    }
    if (m.step == calibration_start) calibration_t0 = Clock::now();
    if (m.decay_steps <= 0) m.decay_steps = std::max<int64_t>(m.max_steps, 1);
    stats = step();
    window_samples += m.cfg.effective_batch();
    const bool last_step = m.max_steps > 0 && m.step >= m.max_steps;
    if (m.step % m.cfg.log_every == 0 || last_step) {
      const double rate = window_samples / std::max(1e-9, seconds_since(window_start));
      std::string line = "step " + std::to_string(m.step) + "/" + (m.max_steps > 0 ? std::to_string(m.max_steps) : "?") +
                         " | loss " + fmt(stats.loss) + " fast " + fmt(stats.fast) + " slow " + fmt(stats.slow) +
                         " | acc " + fmt(stats.action_accuracy, 3) + " | lr " + fmt(stats.lr * 1e4, 3) +
                         "e-4 | gnorm " + fmt(stats.grad_norm, 3) + " | " + fmt(rate, 1) + " samples/s";
      if (m.device.is_cuda()) line += " " + fmt(rate * m.flops_per_sample / 1e12, 2) + " TFLOP/s";
      line += " | seen " + std::to_string(m.samples) + " | " + clock_text(seconds_since(t0));
      m.say(line);
      window_start = Clock::now();
      window_samples = 0;
    }
    const bool eval_now = (m.cfg.eval_every > 0 && m.step % m.cfg.eval_every == 0) || last_step;
    if (eval_now && !m.val_batches.empty()) {
      eval = evaluate();
      have_eval = true;
      eval_step = m.step;
      m.say("eval step " + std::to_string(m.step) + " | " + eval.describe());
      if (eval.loss < m.best_val) {
        m.best_val = eval.loss;
        save_checkpoint(best.string());
        export_weights((out / "best.mfw").string());
      }
    }
    if (m.metrics.is_open()) {
      m.metrics << m.step << ',' << m.samples << ',' << fmt(seconds_since(t0), 1) << ',' << fmt(stats.loss, 5) << ','
                << fmt(stats.fast, 5) << ',' << fmt(stats.slow, 5) << ',' << stats.lr << ',' << fmt(stats.grad_norm, 4)
                << ',' << fmt(stats.samples_per_second, 2);
      if (eval_now && have_eval) {
        m.metrics << ',' << fmt(eval.loss, 5) << ',' << fmt(eval.fast, 5) << ',' << fmt(eval.slow, 5) << ','
                  << fmt(eval.action_accuracy, 4) << ',' << fmt(eval.balanced_accuracy, 4) << '\n';
      } else {
        m.metrics << ",,,,,\n";
      }
    }
    if (m.cfg.checkpoint_every > 0 && m.step % m.cfg.checkpoint_every == 0) {
      // metrics.csv on disk reaches the checkpoint's step, so a copy of the two taken
      // together (a run carried to another machine) has no gap when it resumes.
      if (m.metrics.is_open()) m.metrics.flush();
      save_checkpoint(last.string());
    }
  }
  if (!m.val_batches.empty() && (!have_eval || eval_step != m.step)) {
    // Stopped by the time budget between evaluations: the final network is still evaluated.
    eval = evaluate();
    m.say("eval step " + std::to_string(m.step) + " (final) | " + eval.describe());
    if (eval.loss < m.best_val) m.best_val = eval.loss;
  }
  save_checkpoint(last.string());
  summary.weights_path = (out / "model.mfw").string();
  export_weights(summary.weights_path);
  summary.steps = m.step;
  summary.samples = m.samples;
  summary.last_loss = stats.loss;
  summary.last_eval = eval;
  summary.best_val_loss = m.best_val;
  summary.seconds = seconds_since(t0);
  summary.samples_per_second = (m.samples - start_samples) / std::max(1e-9, summary.seconds);
  summary.cpu_seconds = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  summary.phases = m.phases;
  // Per CPU-second too: on a shared machine the wall-clock rate says more about the neighbours.
  m.say("mapfw train: done, " + std::to_string(m.step) + " steps, " + std::to_string(m.samples) + " samples, " +
        fmt(summary.samples_per_second, 1) + " samples/s wall, " +
        fmt((m.samples - start_samples) / std::max(1e-9, summary.cpu_seconds), 1) +
        " samples per process CPU-second; weights " + summary.weights_path +
        " (results name a model by its file's SHA-256: sha256sum, or mapfw model info)");
  m.say("mapfw train: step time " + m.phases.shares() + " of " + fmt(m.phases.total(), 1) + " s");
  return summary;
}

}  // namespace mapfw::train
