#include "eval_out.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <iterator>
#include <sstream>

#include "command_registry.hpp"

namespace mapfw::app {

std::string episode_identity(const eval::SuiteRecord& r) {
  const auto& e = r.episode;
  std::ostringstream key;
  key << r.suite << '\n' << r.family << '\n' << e.solver << '\n' << e.model_hash << '\n' << e.map_hash << '\n'
      << e.agents << '\n' << e.seed << '\n' << e.max_steps << '\n' << e.instance_scheme;
  return key.str();
}

namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A line written by a killed run may end without its newline: it is cut off, the rest kept.
std::string without_torn_line(const std::string& path, std::string text) {
  if (text.empty() || text.back() == '\n') return text;
  const size_t keep = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
  std::filesystem::resize_file(path, keep);
  std::cerr << "note: --out " << path << ": its last line was cut off (a run that was killed while writing); dropped it\n";
  text.resize(keep);
  return text;
}

}  // namespace

EpisodeFile::EpisodeFile(std::string path, Mode mode) : path_(std::move(path)) {
  std::error_code ec;
  const bool exists = std::filesystem::exists(path_, ec);
  if (exists && std::filesystem::is_directory(path_, ec))
    throw CommandFailed("--out " + path_ + ": is a directory, not a file", ExitCode::Usage);
  if (mode == Mode::Create && exists && std::filesystem::file_size(path_, ec) > 0)
    throw CommandFailed("--out " + path_ + " already holds results; --resume runs only the episodes missing from it, "
                        "--force overwrites it", ExitCode::Usage);
  if (mode == Mode::Resume && exists) {
    std::istringstream text(without_torn_line(path_, read_all(path_)));
    earlier_ = eval::parse_results_jsonl(text, path_);  // InputError naming the line: exit 2
    for (const auto& r : earlier_) held_.insert(episode_identity(r));
  }
  const int flags = O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC | (mode == Mode::Force ? O_TRUNC : 0);
  fd_ = ::open(path_.c_str(), flags, 0644);
  if (fd_ < 0) throw CommandFailed("--out " + path_ + ": cannot write: " + std::strerror(errno), ExitCode::Failed);
}

EpisodeFile::~EpisodeFile() {
  if (fd_ >= 0) ::close(fd_);
}

void EpisodeFile::check_belongs_to(const std::vector<eval::SuiteRecord>& run) const {
  std::set<std::string> identities;
  for (const auto& r : run) identities.insert(episode_identity(r));
  for (size_t i = 0; i < earlier_.size(); ++i) {
    const auto& r = earlier_[i];
    if (identities.count(episode_identity(r))) continue;
    // In words: the fields of this line that no episode of this run has.
    std::string differs;
    auto field = [&](const std::string& name, const std::string& value,
                     const std::function<bool(const eval::SuiteRecord&)>& same) {
      for (const auto& x : run)
        if (same(x)) return;
      differs += (differs.empty() ? "" : ", ") + name + " " + (value.empty() ? "(none)" : value);
    };
    const auto& e = r.episode;
    field("suite", r.suite, [&](const auto& x) { return x.suite == r.suite; });
    field("family", r.family, [&](const auto& x) { return x.family == r.family; });
    field("solver", e.solver, [&](const auto& x) { return x.episode.solver == e.solver; });
    field("model", e.model_hash, [&](const auto& x) { return x.episode.model_hash == e.model_hash; });
    field("agents", std::to_string(e.agents), [&](const auto& x) { return x.episode.agents == e.agents; });
    field("seed", std::to_string(e.seed), [&](const auto& x) { return x.episode.seed == e.seed; });
    field("horizon", std::to_string(e.max_steps), [&](const auto& x) { return x.episode.max_steps == e.max_steps; });
    field("map " + e.map_name, "", [&](const auto& x) { return x.episode.map_hash == e.map_hash; });
    field("instance scheme", e.instance_scheme, [&](const auto& x) { return x.episode.instance_scheme == e.instance_scheme; });
    if (differs.empty()) differs = "a combination of map, agents, seed and solver";
    throw CommandFailed("--resume: " + path_ + " episode " + std::to_string(i + 1) +
                            " is not one of this run's (" + differs +
                            " not in this run): a resume needs the same suite, maps, solvers, model and options", ExitCode::Usage);
  }
}

void EpisodeFile::append(const eval::SuiteRecord& record) {
  const std::string line = eval::suite_record_json(record) + "\n";
  for (size_t written = 0; written < line.size();) {
    const ssize_t n = ::write(fd_, line.data() + written, line.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw CommandFailed("--out " + path_ + ": writing failed: " + std::strerror(errno), ExitCode::Failed);
    written += static_cast<size_t>(n);
  }
  ++appended_;
}

}  // namespace mapfw::app
