// mapfw bench soak: the service under faults. A coordinator (`mapfw serve`) and
// several workers (`mapfw work`) on loopback run one large eval job (cheap
// solver, small maps) and one small datagen job, while workers are SIGKILLed at
// random while they hold leases and the coordinator is SIGKILLed and restarted
// on the same files, at evenly spread points of the jobs' progress. At the end
// both jobs must be DONE, the SQLite file must hold every episode exactly once
// (each from its shard's completed attempt, equal to an in-process run), and
// every datagen shard file must verify. Prints the figures; exit 1 on any loss,
// duplicate or damaged file.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <regex>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "child_process.hpp"
#include "cli_util.hpp"
#include "command_registry.hpp"
#include "mapfw/client/client.hpp"
#include "mapfw/core/sha256.hpp"
#include "mapfw/proto/job_spec.hpp"
#include "mapfw/proto/security.hpp"
#include "mapfw/storage/sqlite.hpp"
#include "mapfw/tokens/shard.hpp"
#include "mapfw/worker/shard_runner.hpp"

namespace {

namespace fs = std::filesystem;
namespace v1 = mapfw::v1;
using Clock = std::chrono::steady_clock;

struct Options {
  int episodes = 10000, datagen_episodes = 40, workers = 4;
  int worker_kills = 100, coordinator_restarts = 10;
  int shard_size = 10, pause_ms = 20, lease_ms = 3000, max_attempts = 10;
  unsigned seed = 1;
  double time_limit_s = 3600;
  std::string dir;
  bool json = false, recheck = true;
};

constexpr int kMapsPerJob = 10;  // eval episodes = maps x seeds (one agent count, one solver)
const char* const kToken = "soak-token";

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

v1::JobSpec eval_spec(const Options& o) {
  v1::JobSpec spec;
  spec.set_spec_version(mapfw::proto::kSpecVersion);
  spec.set_kind(v1::EVAL);
  spec.set_name("soak-eval");
  auto* g = spec.mutable_instances()->mutable_generated();
  g->set_family("random");
  g->set_count(kMapsPerJob);
  spec.add_agents(8);
  const int seeds = (o.episodes + kMapsPerJob - 1) / kMapsPerJob;
  for (int s = 0; s < seeds; ++s) spec.add_seeds(static_cast<uint64_t>(s));
  spec.add_solvers()->set_name("greedy");  // the cheapest solver: the soak is about the service
  spec.set_horizon(64);
  spec.set_shard_size(o.shard_size);
  spec.set_max_attempts(o.max_attempts);
  return mapfw::proto::with_defaults(spec);
}

v1::JobSpec datagen_spec(const Options& o) {
  v1::JobSpec spec;
  spec.set_spec_version(mapfw::proto::kSpecVersion);
  spec.set_kind(v1::DATAGEN);
  spec.set_name("soak-datagen");
  auto* g = spec.mutable_instances()->mutable_generated();
  g->set_family("random");
  g->set_count(4);
  spec.add_agents(4);
  const int seeds = (o.datagen_episodes + 3) / 4;
  for (int s = 0; s < seeds; ++s) spec.add_seeds(static_cast<uint64_t>(s));
  spec.set_horizon(64);
  spec.set_shard_size(4);
  spec.set_max_attempts(o.max_attempts);
  spec.set_time_limit_ms(50);
  return mapfw::proto::with_defaults(spec);
}

// The coordinator and the workers, each a real `mapfw` process of this binary.
class Fleet {
 public:
  Fleet(const Options& o, fs::path dir) : o_(o), dir_(std::move(dir)), binary_(fs::read_symlink("/proc/self/exe").string()) {
    token_file_ = (dir_ / "token").string();
    std::ofstream(token_file_) << kToken << "\n";
    fs::permissions(token_file_, fs::perms::owner_read | fs::perms::owner_write);
    db_ = (dir_ / "soak.sqlite").string();
  }

  const std::string& db() const { return db_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  mapfw::client::Client client() const { return mapfw::client::Client({address(), kToken, {}, 5000}); }

  // Starts the coordinator; a restart reuses the first start's port (workers keep their address).
  void start_coordinator() {
    for (int attempt = 0; attempt < 20; ++attempt) {
      const std::string log = (dir_ / ("serve-" + std::to_string(coordinator_starts_) + ".log")).string();
      coordinator_ = std::make_unique<mapfw::app::BackgroundChild>(
          std::vector<std::string>{binary_, "serve", "--db", db_, "--port", std::to_string(port_), "--no-metrics",
                                   "--token-file", token_file_, "--lease-ms", std::to_string(o_.lease_ms),
                                   "--heartbeat-ms", std::to_string(std::max(50, o_.lease_ms / 6))},
          log);
      ++coordinator_starts_;
      const std::regex listening("listening on 127\\.0\\.0\\.1:([0-9]+)");
      for (int waited = 0; waited < 30000; waited += 20) {
        std::smatch m;
        const std::string out = coordinator_->output();
        if (std::regex_search(out, m, listening)) {
          port_ = std::stoi(m[1].str());
          return;
        }
        if (coordinator_->wait(0) >= 0) break;  // it exited (e.g. the port is not free yet): try again
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      coordinator_->kill_now();
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
    throw mapfw::app::CommandFailed("bench soak: the coordinator did not start (see " + dir_.string() + "/serve-*.log)");
  }

  void kill_coordinator() { coordinator_->kill_now(); }

  void start_worker() {
    const std::string name = "soak-" + std::to_string(next_worker_++);
    workers_[name] = std::make_unique<mapfw::app::BackgroundChild>(
        std::vector<std::string>{binary_, "work", "--coordinator", address(), "--token-file", token_file_, "--name", name,
                                 "--cache-dir", (dir_ / "cache").string(), "--pause-ms", std::to_string(o_.pause_ms)},
        (dir_ / (name + ".log")).string());
  }

  // Workers that ended by themselves (none should: only SIGKILL or SIGTERM ends one).
  std::vector<std::string> reap_exited() {
    std::vector<std::string> out;
    for (auto it = workers_.begin(); it != workers_.end();) {
      const int rc = it->second->wait(0);
      if (rc >= 0) {
        out.push_back(it->first + " exited with " + std::to_string(rc) + ": " + last_line(it->second->output()));
        it = workers_.erase(it);
      } else {
        ++it;
      }
    }
    return out;
  }

  std::vector<std::string> live_names() const {
    std::vector<std::string> out;
    for (const auto& [name, child] : workers_) out.push_back(name);
    return out;
  }

  void kill_worker(const std::string& name) {
    workers_.at(name)->kill_now();
    workers_.erase(name);
  }

  // SIGTERM to everyone; the number of workers that did not exit 0.
  int stop_all() {
    int bad = 0;
    for (auto& [name, child] : workers_) child->signal(SIGTERM);
    for (auto& [name, child] : workers_)
      if (child->wait(30000) != 0) ++bad;
    workers_.clear();
    if (coordinator_ && coordinator_->running()) {
      coordinator_->signal(SIGTERM);
      if (coordinator_->wait(30000) < 0) coordinator_->kill_now();
    }
    return bad;
  }

 private:
  static std::string last_line(const std::string& text) {
    const auto end = text.find_last_not_of('\n');
    if (end == std::string::npos) return "";
    const auto start = text.rfind('\n', end);
    return text.substr(start == std::string::npos ? 0 : start + 1, end - (start == std::string::npos ? 0 : start + 1) + 1);
  }

  const Options& o_;
  fs::path dir_;
  std::string binary_, token_file_, db_;
  int port_ = 0, coordinator_starts_ = 0, next_worker_ = 0;
  std::unique_ptr<mapfw::app::BackgroundChild> coordinator_;
  std::map<std::string, std::unique_ptr<mapfw::app::BackgroundChild>> workers_;
};

// Names of the workers the coordinator's file says hold a lease now.
std::set<std::string> lease_holders(mapfw::storage::Database& db) {
  std::set<std::string> out;
  try {
    auto st = db.prepare("SELECT w.name FROM shards s JOIN workers w ON w.id = s.worker_id WHERE s.state = ?");
    st.bind(1, static_cast<int64_t>(v1::LEASED));
    while (st.step()) out.insert(st.text(0));
  } catch (const std::exception&) {
    // busy while the coordinator writes: the caller asks again
  }
  return out;
}

int64_t scalar(mapfw::storage::Database& db, const std::string& sql, int64_t job) {
  auto st = db.prepare(sql);
  if (job > 0) st.bind(1, job);
  return st.step() ? st.int64(0) : -1;
}

struct Figures {
  int64_t worker_kills = 0, kills_skipped = 0, coordinator_restarts = 0, unexpected_exits = 0;
  int64_t attempts = 0, expired = 0, returned = 0, duplicates = 0;
  int64_t eval_rows = 0, eval_distinct = 0, datagen_files = 0, datagen_instances = 0;
  double wall_s = 0;
  std::vector<std::string> problems;
};

// Everything the soak promises, read from the coordinator's own file after it stopped.
void verify(const Options& o, const std::string& db_path, int64_t eval_job, const v1::JobSpec& eval, int64_t datagen_job,
            Figures& f) {
  mapfw::storage::Database db(db_path);
  auto problem = [&](const std::string& p) { f.problems.push_back(p); };
  for (const int64_t job : {eval_job, datagen_job}) {
    if (job <= 0) continue;
    const int64_t state = scalar(db, "SELECT state FROM jobs WHERE id = ?", job);
    if (state != v1::DONE) problem("job " + std::to_string(job) + " is in state " + std::to_string(state) + ", not DONE");
    const int64_t open = scalar(db, "SELECT COUNT(*) FROM shards WHERE job_id = ? AND state != " + std::to_string(v1::COMPLETED), job);
    if (open != 0) problem("job " + std::to_string(job) + ": " + std::to_string(open) + " shard(s) not completed");
  }
  const int64_t total = scalar(db, "SELECT episodes FROM jobs WHERE id = ?", eval_job);
  f.eval_rows = scalar(db, "SELECT COUNT(*) FROM episodes WHERE job_id = ?", eval_job);
  f.eval_distinct = scalar(db, "SELECT COUNT(DISTINCT episode_index) FROM episodes WHERE job_id = ?", eval_job);
  const int64_t in_range =
      scalar(db, "SELECT COUNT(*) FROM episodes WHERE job_id = ? AND episode_index >= 0 AND episode_index < " + std::to_string(total), eval_job);
  if (f.eval_rows != total || f.eval_distinct != total || in_range != total)
    problem("eval job: " + std::to_string(f.eval_rows) + " rows, " + std::to_string(f.eval_distinct) + " distinct, " +
            std::to_string(in_range) + " in range, of " + std::to_string(total) + " episodes");
  // Each row from its shard's one accepted attempt: no mix of a redone shard's two runs.
  const int64_t mixed = scalar(db,
                               "SELECT COUNT(*) FROM episodes e JOIN shards s ON s.job_id = e.job_id AND s.shard_index = e.shard_index "
                               "WHERE e.job_id = ? AND (s.completed_attempt IS NULL OR e.attempt != s.completed_attempt "
                               "OR e.episode_index < s.first_episode OR e.episode_index >= s.first_episode + s.episode_count)",
                               eval_job);
  if (mixed != 0) problem("eval job: " + std::to_string(mixed) + " row(s) not from their shard's completed attempt");
  f.attempts = scalar(db, "SELECT COUNT(*) FROM attempts", 0);
  f.expired = scalar(db, "SELECT COUNT(*) FROM attempts WHERE outcome = 'expired'", 0);
  f.returned = scalar(db, "SELECT COUNT(*) FROM attempts WHERE outcome = 'returned'", 0);
  f.duplicates = std::max<int64_t>(0, scalar(db, "SELECT value FROM counters WHERE name = 'duplicate_completions'", 0));

  if (o.recheck) {  // the stored outcomes equal an in-process run of the same spec (wall time aside)
    const auto expected = mapfw::worker::run_eval_job(eval);
    auto st = db.prepare(
        "SELECT episode_index, solver, map_hash, agents, seed, csr, isr, soc, makespan, steps FROM episodes "
        "WHERE job_id = ? ORDER BY episode_index");
    st.bind(1, eval_job);
    size_t i = 0, differ = 0;
    for (; st.step(); ++i) {
      if (i >= expected.size()) break;
      const auto& e = expected[i];
      const bool same = st.int64(0) == e.episode_index() && st.text(1) == e.solver() && st.text(2) == e.map_hash() &&
                        st.int64(3) == e.agents() && static_cast<uint64_t>(st.int64(4)) == e.seed() && st.real(5) == e.csr() &&
                        st.real(6) == e.isr() && st.int64(7) == e.soc() && st.int64(8) == e.makespan() &&
                        st.int64(9) == e.steps();
      if (!same) ++differ;
    }
    if (i != expected.size() || differ != 0)
      problem("eval job: " + std::to_string(differ) + " stored outcome(s) differ from the in-process run (" +
              std::to_string(i) + " rows read, " + std::to_string(expected.size()) + " expected)");
  }

  if (datagen_job > 0) {
    const int64_t shards = scalar(db, "SELECT shards FROM jobs WHERE id = ?", datagen_job);
    auto st = db.prepare("SELECT shard_index, path, size, sha256 FROM shard_files WHERE job_id = ? ORDER BY shard_index");
    st.bind(1, datagen_job);
    std::set<std::string> instances;
    while (st.step()) {
      ++f.datagen_files;
      const std::string path = (fs::path(db_path + ".files") / st.text(1)).string();
      const std::string where = "datagen shard " + std::to_string(st.int64(0)) + " (" + path + ")";
      try {
        const std::string bytes = mapfw::proto::read_file_bytes(path);
        if (static_cast<int64_t>(bytes.size()) != st.int64(2) || mapfw::sha256_hex(bytes) != st.text(3))
          problem(where + ": size or SHA-256 differs from its row");
        const mapfw::tokens::ShardReader reader(path);
        reader.verify();
        for (const auto& e : reader.episodes()) {
          ++f.datagen_instances;
          if (!instances.insert(e.instance).second) problem(where + ": instance " + e.instance + " is in two files");
        }
      } catch (const std::exception& e) {
        problem(where + ": " + e.what());
      }
    }
    if (f.datagen_files != shards)
      problem("datagen job: " + std::to_string(f.datagen_files) + " shard files for " + std::to_string(shards) + " shards");
  }
}

void run(const Options& o) {
  if (o.worker_kills < 0 || o.coordinator_restarts < 0) throw mapfw::app::CommandFailed("kills and restarts must be >= 0", mapfw::ExitCode::Usage);
  const fs::path dir = o.dir.empty() ? fs::temp_directory_path() / ("mapfw-soak-" + std::to_string(::getpid())) : fs::path(o.dir);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto t0 = Clock::now();
  const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.time_limit_s));
  Fleet fleet(o, dir);
  fleet.start_coordinator();
  const v1::JobSpec eval = eval_spec(o);
  int64_t datagen_job = 0, eval_job = 0;
  {
    auto client = fleet.client();
    // The datagen job first: shards go out oldest job first, so it runs under the first faults.
    if (o.datagen_episodes > 0) datagen_job = client.submit(datagen_spec(o)).job_id();
    eval_job = client.submit(eval).job_id();
  }
  for (int i = 0; i < o.workers; ++i) fleet.start_worker();
  mapfw::storage::Database db(fleet.db());

  // Events at evenly spaced fractions of the total progress; restarts spread among the kills.
  const int events = o.worker_kills + o.coordinator_restarts;
  std::mt19937 rng(o.seed);
  Figures f;
  int next = 1;
  double fraction = 0;
  bool finished = false;
  auto last_report = Clock::now();
  std::cerr << "bench soak: " << eval.seeds_size() * kMapsPerJob << " eval + " << o.datagen_episodes << " datagen episodes, "
            << o.workers << " workers, " << o.worker_kills << " worker kills, " << o.coordinator_restarts
            << " coordinator restarts; files in " << dir.string() << std::endl;
  while (!finished) {
    if (Clock::now() > deadline) {
      f.problems.push_back("time limit of " + std::to_string(o.time_limit_s) + " s reached at " +
                           std::to_string(static_cast<int>(100 * fraction)) + "% with " + std::to_string(next - 1) + "/" +
                           std::to_string(events) + " faults done");
      break;
    }
    for (const auto& exit : fleet.reap_exited()) {
      ++f.unexpected_exits;
      f.problems.push_back("worker " + exit);
      fleet.start_worker();
    }
    try {
      auto client = fleet.client();
      int64_t done = 0, total = 0;
      finished = true;
      for (const int64_t job : {datagen_job, eval_job}) {
        if (job <= 0) continue;
        const auto s = client.get(job);
        done += s.episodes_done();
        total += s.episodes_total();
        finished = finished && mapfw::client::job_finished(s.state());
      }
      fraction = total > 0 ? static_cast<double>(done) / total : 0;
    } catch (const mapfw::client::RpcError&) {
      finished = false;  // the coordinator is restarting
    }
    while (!finished && next <= events && fraction >= static_cast<double>(next) / (events + 1)) {
      const bool restart = (static_cast<int64_t>(next) * o.coordinator_restarts) / events !=
                           (static_cast<int64_t>(next - 1) * o.coordinator_restarts) / events;
      if (restart) {
        fleet.kill_coordinator();
        fleet.start_coordinator();
        ++f.coordinator_restarts;
      } else {
        // A worker that holds a lease right now (bounded wait for one).
        std::string victim;
        for (const auto wait_until = Clock::now() + std::chrono::seconds(10); victim.empty() && Clock::now() < wait_until;) {
          const auto holders = lease_holders(db);
          std::vector<std::string> candidates;
          for (const auto& name : fleet.live_names())
            if (holders.count(name)) candidates.push_back(name);
          if (!candidates.empty()) victim = candidates[std::uniform_int_distribution<size_t>(0, candidates.size() - 1)(rng)];
          else std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        if (victim.empty()) {
          ++f.kills_skipped;
        } else {
          fleet.kill_worker(victim);
          ++f.worker_kills;
        }
        fleet.start_worker();  // the fleet keeps its size
      }
      ++next;
    }
    if (seconds_since(last_report) >= 10) {
      last_report = Clock::now();
      std::fprintf(stderr, "bench soak: %5.1f%%  %lld worker kills, %lld coordinator restarts, %.0f s\n", 100 * fraction,
                   static_cast<long long>(f.worker_kills), static_cast<long long>(f.coordinator_restarts), seconds_since(t0));
    }
    if (!finished) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  f.wall_s = seconds_since(t0);
  const int bad_stops = fleet.stop_all();
  if (bad_stops) f.problems.push_back(std::to_string(bad_stops) + " worker(s) did not exit 0 on SIGTERM");
  if (next <= events)
    f.problems.push_back("only " + std::to_string(next - 1) + " of " + std::to_string(events) + " faults happened before the end");
  verify(o, fleet.db(), eval_job, eval, datagen_job, f);

  const nlohmann::json summary = {
      {"episodes", f.eval_rows},           {"distinct_episodes", f.eval_distinct}, {"datagen_shard_files", f.datagen_files},
      {"datagen_instances", f.datagen_instances},
      {"worker_kills", f.worker_kills},   {"kills_skipped", f.kills_skipped},   {"coordinator_restarts", f.coordinator_restarts},
      {"attempts", f.attempts},           {"leases_expired", f.expired},        {"leases_returned", f.returned},
      {"duplicate_completions", f.duplicates}, {"unexpected_worker_exits", f.unexpected_exits},
      {"wall_s", f.wall_s},               {"ok", f.problems.empty()},           {"problems", f.problems},
      {"dir", dir.string()}};
  if (o.json) {
    std::cout << summary.dump() << std::endl;
  } else {
    std::printf("bench soak: %s in %.1f s\n", f.problems.empty() ? "OK" : "FAILED", f.wall_s);
    std::printf("  eval episodes stored   %lld (distinct %lld), datagen shard files %lld (%lld instances, all verified)\n",
                static_cast<long long>(f.eval_rows), static_cast<long long>(f.eval_distinct),
                static_cast<long long>(f.datagen_files), static_cast<long long>(f.datagen_instances));
    std::printf("  worker kills           %lld holding a lease (%lld skipped: no holder)\n",
                static_cast<long long>(f.worker_kills), static_cast<long long>(f.kills_skipped));
    std::printf("  coordinator restarts   %lld (SIGKILL, same files)\n", static_cast<long long>(f.coordinator_restarts));
    std::printf("  attempts               %lld (%lld expired, %lld given back), %lld duplicate completions dropped\n",
                static_cast<long long>(f.attempts), static_cast<long long>(f.expired), static_cast<long long>(f.returned),
                static_cast<long long>(f.duplicates));
    for (const auto& p : f.problems) std::printf("  problem: %s\n", p.c_str());
  }
  if (!f.problems.empty()) throw mapfw::app::CommandFailed("bench soak: " + std::to_string(f.problems.size()) + " problem(s)", mapfw::ExitCode::Failed);
}

const bool registered = mapfw::app::register_command({"bench-soak", [](CLI::App& root) {
  CLI::App* bench = &mapfw::app::command_group(root, "bench", "Benchmarks (`mapfw bench <what> --help`)");
  auto o = std::make_shared<Options>();
  auto* cmd = bench->add_subcommand(
      "soak", "The service under faults: workers SIGKILLed holding leases, the coordinator SIGKILLed and restarted; "
              "checks that every episode is stored exactly once and every shard file verifies");
  cmd->add_option("--episodes", o->episodes, "eval episodes (rounded up to a multiple of 10)")->check(mapfw::app::positive_number());
  cmd->add_option("--datagen-episodes", o->datagen_episodes, "datagen instances (0: no datagen job)")->check(mapfw::app::non_negative_number());
  cmd->add_option("--workers", o->workers, "worker processes kept running")->check(mapfw::app::positive_number());
  cmd->add_option("--worker-kills", o->worker_kills, "workers SIGKILLed while holding a lease")->check(mapfw::app::non_negative_number());
  cmd->add_option("--coordinator-restarts", o->coordinator_restarts, "coordinator SIGKILLs, each restarted on the same files")
      ->check(mapfw::app::non_negative_number());
  cmd->add_option("--shard-size", o->shard_size, "eval episodes per shard")->check(mapfw::app::positive_number());
  cmd->add_option("--pause-ms", o->pause_ms, "workers sleep this long after each episode (paces the job)")->check(mapfw::app::non_negative_number());
  cmd->add_option("--lease-ms", o->lease_ms, "coordinator lease time")->check(CLI::Range(200, 600000));
  cmd->add_option("--max-attempts", o->max_attempts, "attempts before a shard is failed")->check(CLI::Range(1, 100));
  cmd->add_option("--seed", o->seed, "seed of the choice of victims");
  cmd->add_option("--time-limit-s", o->time_limit_s, "give up (and fail) after this long")->check(mapfw::app::positive_number());
  cmd->add_option("--dir", o->dir, "working folder (wiped first; default: a fresh one in the temporary directory)");
  cmd->add_flag("--json", o->json, "one JSON line of figures instead of the table");
  cmd->add_flag("!--no-recheck", o->recheck, "skip re-running the eval job in process to compare outcomes");
  cmd->callback([o] { run(*o); });
}, 92});

}  // namespace
