// mapfw dataset generate|inspect|export: the expert data pipeline (SPEC §6,
// docs/shards.md). generate runs LaCAM* on our own training distribution and
// writes resumable shard files; inspect checks and summarises a shard; export
// writes NumPy arrays or the Arrow datasets of the field's trainers.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "dataset_manifest.hpp"
#include "training_set_options.hpp"
#include "mapfw/core/sha256.hpp"
#include "mapfw/arrow/trainer_schemas.hpp"
#include "mapfw/core/generators.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/tokens/expert_data.hpp"
#include "mapfw/tokens/decoder.hpp"
#include "mapfw/tokens/npy_export.hpp"
#include "mapfw/tokens/shard.hpp"

namespace {

using mapfw::app::CommandFailed;
namespace tk = mapfw::tokens;
namespace fs = std::filesystem;

// ---- generate ----------------------------------------------------------------

struct GenerateArgs {
  mapfw::app::TrainingSetArgs set;
  std::string out;
  int steps = 128, threads = 1, per_shard = 64;
  int expert_ms = 1000;
  long expert_iterations = 0;
};

template <class Values>
std::string joined(const Values& values) {
  std::string out;
  for (const auto& v : values) out += (out.empty() ? "" : ",") + std::to_string(v);
  return out;
}

// Every option that decides what the shards hold (not --threads), as the folder's manifest records them.
std::vector<mapfw::app::DatasetParameter> shard_parameters(const GenerateArgs& a, const mapfw::app::TrainingSet& set) {
  std::vector<mapfw::app::DatasetParameter> p;
  if (!a.set.maps_file.empty() && !set.maps.empty() && std::filesystem::is_regular_file(a.set.maps_file)) {
    p.push_back({"--maps", "sha256 " + mapfw::sha256_file(a.set.maps_file).sha256_hex});  // its content, wherever it lies
  } else {
    p.push_back({"--families", a.set.families});
    p.push_back({"--map-seed", std::to_string(a.set.map_seed)});
  }
  p.push_back({"--count", std::to_string(set.count)});
  p.push_back({"--agents", joined(set.agents)});
  p.push_back({"--seeds", joined(set.seeds)});
  p.push_back({"--max-steps", std::to_string(a.steps)});
  p.push_back({"--time-limit-ms", std::to_string(a.expert_ms)});
  p.push_back({"--expert-iterations", std::to_string(a.expert_iterations)});
  p.push_back({"--instances-per-shard", std::to_string(a.per_shard)});
  return p;
}

void generate(const GenerateArgs& a) {
  const mapfw::app::TrainingSet set = mapfw::app::training_set(a.set);
  const std::vector<mapfw::MapSpec>& maps = set.maps;
  const std::vector<int>& agents = set.agents;
  const std::vector<uint64_t>& seeds = set.seeds;
  // Before any shard is skipped or written: a folder is resumed only with its own parameters.
  mapfw::app::claim_dataset_folder(a.out, shard_parameters(a, set));
  const auto tasks = tk::plan_tasks(maps.size(), agents, seeds);

  tk::GenerateOptions opt;
  opt.out_dir = a.out;
  opt.threads = a.threads;
  opt.instances_per_shard = a.per_shard;
  opt.horizon = a.steps;
  opt.expert.time_ms = a.expert_ms;
  opt.expert.max_iterations = a.expert_iterations;
  mapfw::app::ProgressLine line("dataset");
  opt.progress = [&](const tk::GenerateProgress& p) {
    char rate[64];
    std::snprintf(rate, sizeof rate, "%zu solved, %llu rows, %.0f rows/s", p.solved,
                  static_cast<unsigned long long>(p.rows), p.wall_s > 0 ? p.rows / p.wall_s : 0.0);
    line.update(p.instances_done, p.instances_total, rate);
  };
  std::cerr << "dataset: " << maps.size() << " maps x " << agents.size() << " agent counts x " << seeds.size()
            << " seeds = " << tasks.size() << " instances, " << a.threads << " threads, expert " << a.expert_ms
            << " ms -> " << a.out << "\n";
  const tk::GenerateSummary s = tk::generate_expert_shards(maps, tasks, opt);
  line.finish();
  std::cerr << "dataset: " << s.solved << "/" << s.instances << " instances solved, " << s.rows << " rows in "
            << s.shards << " shards (" << s.shards_skipped << " already done), " << s.wall_s << " s\n";
  const nlohmann::json j = {{"rows", s.rows},         {"instances", s.instances},
                            {"solved", s.solved},     {"rows_per_core_s", s.rows_per_core_s()},
                            {"rows_generated", s.rows_generated}, {"shards", s.shards},
                            {"shards_skipped", s.shards_skipped}, {"wall_s", s.wall_s},
                            {"cpu_s", s.cpu_s}};
  std::cout << j.dump() << "\n";
}

// ---- inspect -----------------------------------------------------------------

void inspect(const std::string& path, int show_rows, bool json) {
  const tk::ShardReader r(path);
  std::array<uint64_t, 5> hist{};
  uint64_t waits_at_goal = 0;
  tk::ShardRows first;
  for (size_t b = 0; b < r.blocks(); ++b) {
    const tk::ShardRows rows = r.read_block(b);  // CRC-checked
    for (size_t i = 0; i < rows.size(); ++i) {
      ++hist[rows.action[i]];
      // On its goal: the goal offset of slot 0 is (0, 0).
      const auto o = rows.obs_row(i);
      if (rows.action[i] == 0 && o[tk::block_pos(0, tk::kOffGoalRow)] == tk::kTokValueZero &&
          o[tk::block_pos(0, tk::kOffGoalCol)] == tk::kTokValueZero)
        ++waits_at_goal;
    }
    if (first.size() < static_cast<size_t>(show_rows)) first.append(rows);
  }
  if (json) {
    nlohmann::json j = {{"file", path}, {"version", tk::kShardVersion}, {"rows", r.rows()}, {"blocks", r.blocks()},
                        {"block_rows", r.block_rows()}, {"episodes", r.episodes().size()},
                        {"actions", hist}, {"waits_at_goal", waits_at_goal}};
    std::cout << j.dump() << "\n";
    return;
  }
  std::cout << path << ": mapfw shard version " << tk::kShardVersion << ", " << r.rows() << " rows in " << r.blocks()
            << " blocks of up to " << r.block_rows() << ", " << r.episodes().size() << " episodes; every block's CRC verified\n";
  static const char* names[5] = {"wait", "up", "down", "left", "right"};
  std::cout << "actions:";
  for (int a = 0; a < 5; ++a)
    std::cout << "  " << names[a] << " " << hist[a] << " ("
              << (r.rows() ? static_cast<int>(100.0 * hist[a] / r.rows() + 0.5) : 0) << "%)";
  std::cout << "\nwaits at the goal: " << waits_at_goal << "\n";
  const size_t ep_show = std::min<size_t>(r.episodes().size(), 5);
  for (size_t e = 0; e < ep_show; ++e) {
    const auto& ep = r.episodes()[e];
    std::cout << "episode " << e << ": " << ep.instance << "  map hash " << mapfw::hash_hex(ep.map_hash)
              << "  agents " << ep.agents << "  steps " << ep.steps << "  SoC " << ep.soc << "\n";
  }
  if (r.episodes().size() > ep_show) std::cout << "... " << r.episodes().size() - ep_show << " more episodes\n";
  for (size_t i = 0; i < std::min<size_t>(first.size(), static_cast<size_t>(show_rows)); ++i) {
    std::cout << "\nrow " << i << ": episode " << first.episode[i] << " agent " << first.agent[i] << " step "
              << first.step[i] << " action " << names[first.action[i]] << "\n"
              << tk::render(tk::decode(first.obs_row(i)));
  }
}

// ---- export ------------------------------------------------------------------

std::vector<std::string> shard_files(const std::vector<std::string>& inputs) {
  std::vector<std::string> files;
  for (const auto& in : inputs) {
    if (fs::is_directory(in)) {
      std::vector<std::string> found;
      for (const auto& entry : fs::directory_iterator(in))
        if (entry.path().extension() == ".mapfw") found.push_back(entry.path().string());
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else {
      files.push_back(in);
    }
  }
  if (files.empty()) throw CommandFailed("no shard files (*.mapfw) in the inputs", mapfw::ExitCode::Usage);
  return files;
}

struct ExportArgs {
  std::vector<std::string> inputs;
  std::string out, format = "npy", schema = "mapf-world", split = "train";
  uint64_t rows_per_file = 0;
  bool drop_remainder = false;
};

void export_command(const ExportArgs& a) {
  const auto files = shard_files(a.inputs);
  const auto start = std::chrono::steady_clock::now();
  const auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  if (a.format == "npy") {
    const tk::NpyExportSummary s = tk::export_npy(files, a.out);
    std::cerr << "export: " << s.rows << " rows, " << s.episodes << " episodes from " << files.size() << " shards -> "
              << a.out << "\n";
    std::cout << nlohmann::json({{"rows", s.rows}, {"episodes", s.episodes}, {"files", s.files}, {"wall_s", seconds()}}).dump()
              << "\n";
    return;
  }
  namespace ar = mapfw::arrow;
  ar::ArrowExportOptions o;
  o.schema = ar::parse_trainer_schema(a.schema);
  o.out_dir = a.out;
  o.rows_per_file = a.rows_per_file;
  o.drop_remainder = a.drop_remainder;
  o.split = ar::parse_split(a.split);
  o.command = "mapfw dataset export --format arrow --schema " + a.schema + " --split " + a.split + " --out " + a.out;
  for (const auto& in : a.inputs) o.command += " " + in;
  mapfw::app::ProgressLine line("export");
  o.progress = [&](uint64_t done, uint64_t total) {
    char rate[64];
    const double s = seconds();
    std::snprintf(rate, sizeof rate, "rows, %.0f rows/s", s > 0 ? done / s : 0.0);
    line.update(static_cast<size_t>(done), static_cast<size_t>(total), rate);
  };
  const ar::ArrowExportSummary s = ar::export_arrow(files, o);
  line.finish();
  const double wall = seconds();
  std::cerr << "export: " << s.rows << " rows (" << s.episodes << " episodes, " << files.size() << " shards) -> "
            << s.files.size() << " " << a.schema << " Arrow files of up to " << s.rows_per_file << " rows in " << a.out
            << ", " << wall << " s";
  if (s.rows_dropped) std::cerr << "; " << s.rows_dropped << " rows left out (--drop-remainder)";
  std::cerr << "\n";
  if (o.schema == ar::TrainerSchema::MapfGpt && !a.drop_remainder && s.rows % s.rows_per_file != 0 && s.files.size() > 1)
    std::cerr << "export: note: the last file is shorter; MAPF-GPT's loader sizes its buffers by the first file "
                 "(rerun with --drop-remainder for equal files)\n";
  std::cout << nlohmann::json({{"rows", s.rows},
                               {"rows_dropped", s.rows_dropped},
                               {"episodes", s.episodes},
                               {"files", s.files.size()},
                               {"bytes", s.bytes},
                               {"schema", a.schema},
                               {"wall_s", wall},
                               {"rows_per_s", wall > 0 ? s.rows / wall : 0.0}})
                   .dump()
            << "\n";
}

const bool registered = mapfw::app::register_command({"dataset", [](CLI::App& root) {
  auto* cmd = &mapfw::app::command_group(root, "dataset",
                                         "Expert dataset: generate shards with LaCAM* (plain or on-policy), inspect them, "
                                         "export to NumPy or Arrow");

  auto g = std::make_shared<GenerateArgs>();
  auto* gen = cmd->add_subcommand("generate", "Solve instances with LaCAM* and write rows (o_t, o_t+1, a_t) to shard files");
  gen->alias("gen");
  mapfw::app::add_training_set_options(gen, g->set);
  gen->add_option("--max-steps,--steps", g->steps, "horizon: plans longer than this are dropped (--steps: older spelling)")
      ->capture_default_str()
      ->check(mapfw::app::within(mapfw::app::kHorizonBound));
  gen->add_option("--time-limit-ms,--expert-ms", g->expert_ms,
                  "LaCAM* time budget per instance, whole ms (--expert-ms: older spelling)")
      ->capture_default_str()
      ->check(mapfw::app::positive_number());
  gen->add_option("--expert-iterations", g->expert_iterations, "also stop LaCAM* after this many iterations (reproducible)");
  gen->add_option("--threads", g->threads, "worker threads")->capture_default_str()->check(mapfw::app::positive_number());
  gen->add_option("--instances-per-shard", g->per_shard, "instances per shard file")->capture_default_str();
  gen->add_option("--out", g->out, "output directory")->required();
  gen->callback([g] { generate(*g); });

  auto path = std::make_shared<std::string>();
  auto show = std::make_shared<int>(2);
  auto json = std::make_shared<bool>(false);
  auto* ins = cmd->add_subcommand("inspect", "Check a shard (every CRC) and print header, counts, action histogram, a few decoded rows");
  ins->add_option("file", *path, "shard file")->required()->check(CLI::ExistingFile);
  ins->add_option("--rows", *show, "decoded rows to print")->capture_default_str();
  ins->add_flag("--json", *json, "print one JSON object with the counts");
  ins->callback([path, show, json] { inspect(*path, *show, *json); });

  auto ex = std::make_shared<ExportArgs>();
  auto* exp = cmd->add_subcommand("export", "Shards to NumPy .npy columns or to Arrow IPC datasets (MAPF-World, MAPF-GPT)");
  exp->add_option("inputs", ex->inputs, "shard files or directories of shards")->required();
  exp->add_option("--format", ex->format, "npy | arrow")->check(CLI::IsMember({"npy", "arrow"}))->capture_default_str();
  exp->add_option("--schema", ex->schema,
                  "arrow: mapf-world (the release's train-NNNNN.arrow + train.json) | mapf-gpt (input_tensors, gt_actions)")
      ->check(CLI::IsMember({"mapf-world", "mapf-gpt"}))
      ->capture_default_str();
  exp->add_option("--rows-per-file", ex->rows_per_file, "arrow: rows per .arrow file (default 10000 for mapf-world, 2097152 for mapf-gpt)")
      ->check(mapfw::app::positive_number());
  exp->add_option("--split", ex->split,
                  "arrow mapf-world: the split the manifest declares, <split>.json and <split>-NNNNN.arrow "
                  "(mapfw train reads 'train' from --shards, 'val' from --val-shards)")
      ->check(CLI::IsMember({"train", "val"}))
      ->capture_default_str();
  exp->add_flag("--drop-remainder", ex->drop_remainder,
                "arrow: leave out the rows that would make the last file shorter (MAPF-GPT's loader needs equal files)");
  exp->add_option("--out", ex->out, "output directory")->required();
  exp->callback([ex] { export_command(*ex); });
}, 30});

}  // namespace
