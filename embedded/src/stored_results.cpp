#include "mapfw/embedded/stored_results.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "mapfw/client/episode_rows.hpp"
#include "mapfw/client/results_table.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/proto/episode_row.hpp"
#include "mapfw/proto/job_spec.hpp"
#include "mapfw/storage/store.hpp"

namespace mapfw::embedded {
namespace {

constexpr int kPage = 5000;

std::vector<eval::SuiteRecord> job_records(storage::Store& store, int64_t job_id, const v1::JobSpec& spec) {
  // The in-process order, so a report from the file lists episodes like one from `mapfw eval --out`.
  std::vector<v1::EpisodeRow> rows;
  for (int64_t after = -1;;) {
    auto page = store.rows_after(job_id, after, kPage);
    if (page.empty()) break;
    after = page.back().episode_index();
    rows.insert(rows.end(), std::make_move_iterator(page.begin()), std::make_move_iterator(page.end()));
  }
  std::vector<eval::SuiteRecord> out;
  for (const auto& r : client::in_eval_order(spec, std::move(rows))) out.push_back(proto::to_suite_record(r, spec.name(), spec.horizon()));
  return out;
}

}  // namespace

std::vector<eval::SuiteRecord> read_stored_results(const std::string& db_path, const std::vector<int64_t>& job_ids) {
  // The store creates a missing file; a report must not.
  if (!std::filesystem::is_regular_file(db_path)) throw InputError(db_path, 0, "no such results database");
  storage::Store store(db_path);
  std::vector<int64_t> ids = job_ids;
  if (ids.empty()) {
    for (const auto& status : store.list_jobs(1 << 30)) {
      const auto spec = store.job_spec(status.job_id());
      if (spec && spec->kind() == v1::EVAL) ids.push_back(status.job_id());
    }
    std::sort(ids.begin(), ids.end());
  }
  struct Job {
    int64_t id;
    std::vector<eval::SuiteRecord> records;
    std::string mark;
  };
  std::vector<Job> jobs;
  std::map<std::string, std::set<int64_t>> jobs_of_family;
  for (const int64_t id : ids) {
    const auto spec = store.job_spec(id);
    if (!spec) throw InputError(db_path, 0, "--job: no job " + std::to_string(id) + " in this database");
    if (spec->kind() != v1::EVAL)
      throw InputError(db_path, 0, "--job: job " + std::to_string(id) + " is a " + proto::job_kind_name(spec->kind()) +
                                       " job, not an eval job");
    const auto status = store.job_status(id);
    Job& job = jobs.emplace_back(Job{id, job_records(store, id, proto::with_defaults(*spec)),
                                     status ? client::partial_job_mark(*status) : ""});
    for (const auto& r : job.records) jobs_of_family[r.family].insert(id);
  }
  std::vector<eval::SuiteRecord> out;
  for (auto& job : jobs)
    for (auto& r : job.records) {
      if (jobs_of_family[r.family].size() > 1) r.family += " (job " + std::to_string(job.id) + ")";
      r.family += job.mark;
      out.push_back(std::move(r));
    }
  return out;
}

std::vector<std::string> stored_job_lines(const std::string& db_path, const std::vector<int64_t>& job_ids) {
  if (!std::filesystem::is_regular_file(db_path)) throw InputError(db_path, 0, "no such results database");
  storage::Store store(db_path);
  std::vector<int64_t> ids = job_ids;
  if (ids.empty())
    for (const auto& status : store.list_jobs(1 << 30)) ids.push_back(status.job_id());
  std::sort(ids.begin(), ids.end());
  std::vector<std::string> out;
  for (const int64_t id : ids) {
    const auto spec = store.job_spec(id);
    const auto status = store.job_status(id);
    if (!spec || spec->kind() != v1::EVAL || !status) continue;
    const v1::JobSpec s = proto::with_defaults(*spec);
    std::string solvers;
    for (const auto& solver : s.solvers()) solvers += (solvers.empty() ? "" : ",") + solver.name();
    out.push_back("job " + std::to_string(id) + ": " + s.name() + ", horizon " + std::to_string(s.horizon()) +
                  ", time_limit_ms " + std::to_string(s.time_limit_ms()) + ", solvers " + solvers + ", " +
                  proto::job_state_name(status->state()));
  }
  return out;
}

}  // namespace mapfw::embedded
