#include "mapfw/embedded/embedded.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <thread>

#include "mapfw/client/client.hpp"
#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/server/server.hpp"

extern char** environ;

namespace mapfw::embedded {
namespace {

std::string random_hex(size_t bytes) {
  std::random_device rd;  // /dev/urandom
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (size_t i = 0; i < bytes; ++i) {
    const auto b = static_cast<unsigned>(rd() & 0xFF);
    out += digits[b >> 4];
    out += digits[b & 15];
  }
  return out;
}

std::string self_executable() { return std::filesystem::read_symlink("/proc/self/exe").string(); }

// The worker processes; SIGTERM (leases given back) then reaped on destruction.
class WorkerProcesses {
 public:
  // Their stdout and stderr go to /dev/null: the caller reports progress from job statuses.
  void spawn(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) throw std::runtime_error("cannot start worker " + args[0] + ": " + std::strerror(rc));
    pids_.push_back(pid);
  }
  // Workers that have not exited yet.
  int alive() {
    int n = 0;
    for (auto& pid : pids_) {
      if (pid <= 0) continue;
      int status = 0;
      if (waitpid(pid, &status, WNOHANG) == pid) pid = -1;
      else ++n;
    }
    return n;
  }
  void stop() {
    for (pid_t pid : pids_)
      if (pid > 0) kill(pid, SIGTERM);
    for (auto& pid : pids_) {
      if (pid <= 0) continue;
      // Bounded wait: a worker stops within a heartbeat; one that hangs is killed.
      for (int i = 0; i < 100 && waitpid(pid, nullptr, WNOHANG) == 0; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (waitpid(pid, nullptr, WNOHANG) == 0) {
        kill(pid, SIGKILL);
        waitpid(pid, nullptr, 0);
      }
      pid = -1;
    }
  }
  ~WorkerProcesses() { stop(); }

 private:
  std::vector<pid_t> pids_;
};

}  // namespace

struct LocalService::Impl {
  struct RemoveOnExit {
    std::string path;
    ~RemoveOnExit() {
      if (!path.empty()) std::filesystem::remove(path);
    }
  };
  EmbeddedOptions options;
  std::string db_path, token, token_file, address;
  RemoveOnExit remove_token;  // declared before the server and workers: removed after they stop
  std::unique_ptr<server::Server> server;
  WorkerProcesses workers;
};

LocalService::LocalService(const EmbeddedOptions& options) : impl_(std::make_unique<Impl>()) {
  if (options.workers < 1) throw std::runtime_error("--workers must be at least 1");
  Impl& s = *impl_;
  s.options = options;
  const auto tmp = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(getpid()) + "-" + random_hex(4);
  s.db_path = options.db_path.empty() ? (tmp / ("mapfw-embedded-" + tag + ".sqlite")).string() : options.db_path;

  // A fresh secret for this run, handed to the workers in a private file.
  s.token = random_hex(24);
  s.token_file = (tmp / ("mapfw-embedded-" + tag + ".token")).string();
  {
    const int fd = ::open(s.token_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (fd < 0 || ::write(fd, s.token.data(), s.token.size()) != static_cast<ssize_t>(s.token.size())) {
      if (fd >= 0) ::close(fd);
      throw std::runtime_error(s.token_file + ": cannot write the token file");
    }
    ::close(fd);
  }
  s.remove_token.path = s.token_file;

  server::ServerOptions so;
  so.db_path = s.db_path;
  so.address = "127.0.0.1:0";
  so.token = s.token;
  so.lease_ms = options.lease_ms;
  so.heartbeat_ms = options.heartbeat_ms;
  so.solver_known = options.solver_known ? options.solver_known : [](const std::string& n) { return eval::solver_exists(n); };
  so.solver_model_problem = eval::solver_model_problem;
  s.server = std::make_unique<server::Server>(so);
  s.address = "127.0.0.1:" + std::to_string(s.server->port());
}

LocalService::~LocalService() { stop(); }

const std::string& LocalService::address() const { return impl_->address; }
const std::string& LocalService::token() const { return impl_->token; }
const std::string& LocalService::db_path() const { return impl_->db_path; }

void LocalService::start_workers() {
  Impl& s = *impl_;
  const std::string program = s.options.worker_program.empty() ? self_executable() : s.options.worker_program;
  for (int i = 0; i < s.options.workers; ++i)
    s.workers.spawn({program, "work", "--coordinator", s.address, "--token-file", s.token_file, "--threads",
                     std::to_string(s.options.worker_threads), "--name", "embedded-" + std::to_string(i), "--parent-pid",
                     std::to_string(getpid())});
}

int LocalService::workers_alive() { return impl_->workers.alive(); }

void LocalService::stop() {
  impl_->workers.stop();
  if (impl_->server) impl_->server->shutdown();
}

EmbeddedResult run_embedded(const std::vector<v1::JobSpec>& specs, const EmbeddedOptions& options) {
  LocalService service(options);
  EmbeddedResult result;
  result.db_path = service.db_path();
  client::Client client({service.address(), service.token(), {}, 15000});
  // Submitted before the workers start, so their first lease finds work (and a
  // refused spec starts no process). An RpcError keeps its code for the caller.
  std::vector<v1::JobStatus> earlier;
  for (const auto& job : client.list(1 << 20))
    if (!client::job_finished(job.state())) earlier.push_back(job);
  result.jobs = client::submit_jobs(client, specs, options.model_path);
  if (!earlier.empty() && options.earlier_jobs) options.earlier_jobs(earlier);
  service.start_workers();

  client::RunJobsOptions ro;
  ro.progress = options.progress;
  ro.poll_ms = 50;  // the job's end is noticed within 50 ms
  ro.check = [&] {
    if (!result.interrupted && options.interrupted && options.interrupted()) {
      // Cancelled, the jobs count as finished: wait_for_jobs then fetches the rows they stored.
      result.interrupted = true;
      for (const auto& job : result.jobs)
        if (!client::job_finished(client.get(job.job_id).state())) client.cancel(job.job_id);
      return;
    }
    if (result.interrupted) return;  // the workers may have had the Ctrl-C too
    if (service.workers_alive() == 0) throw std::runtime_error("every worker process exited before the jobs ended");
  };
  client::wait_for_jobs(client, result.jobs, ro);
  service.stop();
  return result;
}

}  // namespace mapfw::embedded
