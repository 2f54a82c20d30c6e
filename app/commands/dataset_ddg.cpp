// mapfw dataset ddg: on-policy expert rows (docs/shards.md, "On-policy rows"): the
// model's Fast argmax rollouts on training instances, LaCAM* probes to find where
// it goes wrong, the expert's rows from there, deduplicated and capped per action.
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "training_set_options.hpp"
#include "precision_option.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/model/engine.hpp"
#include "mapfw/model/policies.hpp"
#include "mapfw/tokens/ddg.hpp"

namespace {

using mapfw::app::CommandFailed;
namespace tk = mapfw::tokens;

struct DdgArgs {
  std::string model, precision;
  mapfw::app::TrainingSetArgs set;
  int threads = 1;
  tk::DdgOptions o;
};

void run(DdgArgs& a) {
  const mapfw::app::TrainingSet set = mapfw::app::training_set(a.set);
  const std::vector<mapfw::MapSpec>& maps = set.maps;
  const std::vector<int>& agents = set.agents;
  const std::vector<uint64_t>& seeds = set.seeds;
  const auto tasks = tk::plan_tasks(maps.size(), agents, seeds);

  std::unique_ptr<mapfw::model::ModelPolicy> policy;
  try {
    mapfw::model::EngineOptions eo;
    eo.threads = a.threads;
    eo.precision = mapfw::app::precision_of(a.precision);
    policy = mapfw::model::make_model_batch_policy("mapfw-fast", mapfw::model::load_engine(a.model, eo));
  } catch (const mapfw::InputError& e) {
    throw CommandFailed(std::string("--model: ") + e.what(), mapfw::ExitCode::Usage);
  }
  a.o.threads = a.threads;

  mapfw::app::ProgressLine line("ddg");
  std::cerr << "ddg: " << maps.size() << " maps x " << agents.size() << " agent counts x " << seeds.size()
            << " seeds = " << tasks.size() << " instances, model " << a.model << " (Fast, argmax), probes every "
            << a.o.probe_every << " steps (" << a.o.probe_ms << " ms), labels " << a.o.label_steps << " steps ("
            << a.o.label_ms << " ms) -> " << a.o.out_dir << "\n";
  tk::DdgSummary s;
  try {
    s = tk::generate_ddg(maps, tasks, *policy, a.o, [&](const tk::DdgProgress& p) {
      char extra[96];
      std::snprintf(extra, sizeof extra, "%zu divergences, %llu rows kept, %.0f s", p.divergences,
                    static_cast<unsigned long long>(p.rows_kept), p.wall_s);
      line.update(p.instances_done, p.instances_total, extra);
    });
  } catch (const mapfw::InputError& e) {
    throw CommandFailed(e.what(), mapfw::ExitCode::Usage);
  } catch (const std::invalid_argument& e) {
    throw CommandFailed(e.what(), mapfw::ExitCode::Usage);
  }
  line.finish();

  static const char* names[5] = {"wait", "up", "down", "left", "right"};
  std::cerr << "ddg: " << s.instances << " instances rolled out (" << s.model_solved << " solved by the model";
  if (s.instances_skipped) std::cerr << ", " << s.instances_skipped << " not started: --total-expert-s spent";
  std::cerr << "), " << s.divergences_found << " divergence points found (" << s.divergences_per_instance()
            << " per instance), " << s.divergences << " labelled\n"
            << "ddg: rows: " << s.rows_labelled << " labelled, " << s.rows_duplicate << " duplicates, " << s.rows_capped
            << " over the per-action cap, " << s.rows_kept << " kept:";
  for (int k = 0; k < 5; ++k) std::cerr << " " << names[k] << " " << s.rows_per_action[k];
  std::cerr << "\nddg: " << s.shards << " shards in " << a.o.out_dir << "; rollouts " << s.rollout_s << " s, expert "
            << s.expert_s << " s, CPU "
            << s.cpu_s << " s (" << s.rows_per_cpu_s() << " rows per CPU second), wall " << s.wall_s << " s\n";
  if (s.rows_kept == 0) std::cerr << "ddg: note: no rows: the model went wrong nowhere the probes could see\n";
  std::cout << nlohmann::json({{"instances", s.instances},
                               {"instances_skipped", s.instances_skipped},
                               {"model_solved", s.model_solved},
                               {"divergences_found", s.divergences_found},
                               {"divergences", s.divergences},
                               {"divergences_per_instance", s.divergences_per_instance()},
                               {"rows_labelled", s.rows_labelled},
                               {"rows_duplicate", s.rows_duplicate},
                               {"rows_capped", s.rows_capped},
                               {"rows", s.rows_kept},
                               {"rows_per_action", s.rows_per_action},
                               {"shards", s.shards},
                               {"rollout_s", s.rollout_s},
                               {"expert_s", s.expert_s},
                               {"cpu_s", s.cpu_s},
                               {"wall_s", s.wall_s},
                               {"rows_per_cpu_s", s.rows_per_cpu_s()}})
                   .dump()
            << "\n";
}

void setup(CLI::App& root) {
  CLI::App& group = mapfw::app::command_group(root, "dataset", "Expert dataset");
  auto a = std::make_shared<DdgArgs>();
  auto* cmd = group.add_subcommand("ddg", "On-policy rows: roll out a model, find where it goes wrong (LaCAM* probes), "
                                          "write the expert's rows from there as shards");
  cmd->footer("Rows are deduplicated by (observation, action) and capped per action class; `mapfw train --shards DIR` "
              "reads the folder as is (docs/shards.md, \"On-policy rows\", has the mixing recipe).");
  cmd->add_option("--model", a->model, "weight file (.mfw) of the model to roll out (Fast, argmax)")->required();
  mapfw::app::add_precision_option(cmd, a->precision);
  mapfw::app::add_training_set_options(cmd, a->set);
  cmd->add_option("--max-steps,--steps", a->o.horizon, "rollout horizon (--steps: older spelling)")
      ->capture_default_str()
      ->check(mapfw::app::within(mapfw::app::kHorizonBound));
  cmd->add_option("--probe-every", a->o.probe_every, "steps between LaCAM* probes")->capture_default_str()->check(mapfw::app::positive_number());
  cmd->add_option("--probe-ms", a->o.probe_ms, "LaCAM* budget of one probe (ms)")->capture_default_str()->check(mapfw::app::positive_number());
  cmd->add_option("--label-ms", a->o.label_ms, "LaCAM* budget of a labelled plan (ms); <= --probe-ms reuses the probe's plan")
      ->capture_default_str()->check(mapfw::app::positive_number());
  cmd->add_option("--expert-iterations", a->o.expert_iterations, "also stop every LaCAM* run after this many iterations (reproducible)");
  cmd->add_option("--min-jump", a->o.min_jump, "a segment diverges when the projected makespan grows by more than this")
      ->capture_default_str();
  cmd->add_option("--divergences", a->o.max_divergences, "divergence points labelled per instance, largest jumps first, starts --label-steps apart")
      ->capture_default_str()->check(mapfw::app::non_negative_number());
  cmd->add_option("--label-steps", a->o.label_steps, "expert steps labelled from each divergence point")
      ->capture_default_str()->check(mapfw::app::positive_number());
  cmd->add_option("--instance-expert-ms", a->o.instance_expert_ms, "LaCAM* budget per instance, probes and labels (ms)")
      ->capture_default_str()->check(mapfw::app::positive_number());
  cmd->add_option("--total-expert-s", a->o.total_expert_s, "LaCAM* budget of the run (s): no new batch once spent; 0 = none")
      ->capture_default_str()->check(mapfw::app::non_negative_number());
  cmd->add_option("--max-per-action", a->o.max_per_action, "rows kept per action class; 0 = no cap")->capture_default_str();
  cmd->add_option("--batch", a->o.batch, "instances rolled out together (one forward pass per step)")
      ->capture_default_str()->check(mapfw::app::positive_number());
  cmd->add_option("--threads", a->threads, "engine and expert threads")->capture_default_str()->check(mapfw::app::positive_number());
  cmd->add_option("--instances-per-shard", a->o.instances_per_shard, "instances per shard file")
      ->capture_default_str()->check(mapfw::app::positive_number());
  cmd->add_option("--out", a->o.out_dir, "output folder (new, or without shards)")->required();
  cmd->callback([a] { run(*a); });
}

const bool registered = mapfw::app::register_command({"dataset", setup, 31});

}  // namespace
