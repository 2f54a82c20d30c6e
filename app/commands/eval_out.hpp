#pragma once
// `mapfw eval --out FILE`: the episodes file, one JSON line per episode appended as it ends
// (whole lines, each one write(2), so an interrupted run keeps every finished episode). An
// existing file is never overwritten unless told (--force); --resume reads it and the run skips
// the episodes it already holds, after checking that every one of them belongs to this run.
#include <set>
#include <string>
#include <vector>

#include "mapfw/eval/episode_results.hpp"

namespace mapfw::app {

// What identifies an episode of a run: suite, family, solver, model, map, agents, seed, horizon
// and instance scheme (not its metrics or time).
std::string episode_identity(const eval::SuiteRecord& record);

class EpisodeFile {
 public:
  enum class Mode { Create, Force, Resume };
  // Create refuses a file that exists and is not empty (CommandFailed, exit 2, naming --resume
  // and --force); Force empties it; Resume reads it (a torn last line, left by a killed run, is
  // cut off with a note; any other bad line is an InputError naming the line).
  EpisodeFile(std::string path, Mode mode);
  ~EpisodeFile();
  EpisodeFile(const EpisodeFile&) = delete;
  EpisodeFile& operator=(const EpisodeFile&) = delete;

  // Resume: refuses (exit 2) a file holding an episode that is not one of `run` (this run's
  // episodes, their identity fields filled), naming its line and the fields no episode of this
  // run has, so results of other options are never mixed in.
  void check_belongs_to(const std::vector<eval::SuiteRecord>& run) const;
  bool holds(const std::string& identity) const { return held_.count(identity) > 0; }
  const std::vector<eval::SuiteRecord>& earlier() const { return earlier_; }

  void append(const eval::SuiteRecord& record);  // throws CommandFailed when the write fails
  const std::string& path() const { return path_; }
  size_t appended() const { return appended_; }

 private:
  std::string path_;
  int fd_ = -1;
  std::vector<eval::SuiteRecord> earlier_;
  std::set<std::string> held_;
  size_t appended_ = 0;
};

}  // namespace mapfw::app
