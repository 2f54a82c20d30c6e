#include "mapfw/embedded/stored_results.hpp"

#include <algorithm>
#include <filesystem>

#include "mapfw/client/episode_rows.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/proto/episode_row.hpp"
#include "mapfw/proto/job_spec.hpp"
#include "mapfw/storage/store.hpp"

namespace mapfw::embedded {
namespace {

constexpr int kPage = 5000;

void append_job(storage::Store& store, int64_t job_id, const v1::JobSpec& spec, std::vector<eval::SuiteRecord>& out) {
  // The in-process order, so a report from the file lists episodes like one from `mapfw eval --out`.
  std::vector<v1::EpisodeRow> rows;
  for (int64_t after = -1;;) {
    auto page = store.rows_after(job_id, after, kPage);
    if (page.empty()) break;
    after = page.back().episode_index();
    rows.insert(rows.end(), std::make_move_iterator(page.begin()), std::make_move_iterator(page.end()));
  }
  for (const auto& r : client::in_eval_order(spec, std::move(rows))) out.push_back(proto::to_suite_record(r, spec.name(), spec.horizon()));
}

}  // namespace

std::vector<eval::SuiteRecord> read_stored_results(const std::string& db_path, std::optional<int64_t> job_id) {
  // The store creates a missing file; a report must not.
  if (!std::filesystem::is_regular_file(db_path)) throw InputError(db_path, 0, "no such results database");
  storage::Store store(db_path);
  std::vector<eval::SuiteRecord> out;
  if (job_id) {
    const auto spec = store.job_spec(*job_id);
    if (!spec) throw InputError(db_path, 0, "--job: no job " + std::to_string(*job_id) + " in this database");
    if (spec->kind() != v1::EVAL)
      throw InputError(db_path, 0, "--job: job " + std::to_string(*job_id) + " is a " +
                                       proto::job_kind_name(spec->kind()) + " job, not an eval job");
    append_job(store, *job_id, proto::with_defaults(*spec), out);
    return out;
  }
  auto jobs = store.list_jobs(1 << 30);
  std::sort(jobs.begin(), jobs.end(), [](const auto& a, const auto& b) { return a.job_id() < b.job_id(); });
  for (const auto& status : jobs) {
    const auto spec = store.job_spec(status.job_id());
    if (spec && spec->kind() == v1::EVAL) append_job(store, status.job_id(), proto::with_defaults(*spec), out);
  }
  return out;
}

}  // namespace mapfw::embedded
