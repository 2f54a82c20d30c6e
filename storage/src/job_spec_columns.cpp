#include "job_spec_columns.hpp"

#include <set>
#include <string>
#include <vector>

namespace mapfw::storage {
namespace {

template <class Values>
std::string comma_list(const Values& values) {
  std::string out;
  for (const auto& v : values) out += (out.empty() ? "" : ",") + std::to_string(v);
  return out;
}

// "generated random x16 from seed 0" or "files warehouse: a.map, b.map".
std::string maps_of(const v1::JobSpec& spec) {
  const auto& in = spec.instances();
  if (in.has_generated())
    return "generated " + in.generated().family() + " x" + std::to_string(in.generated().count()) + " from seed " +
           std::to_string(in.generated().seed());
  std::string names;
  for (const auto& m : in.files().maps()) names += (names.empty() ? "" : ", ") + m.name();
  return "files " + in.files().family() + ": " + names;
}

}  // namespace

void insert_job_spec_columns(Database& db, int64_t job_id, const v1::JobSpec& spec) {
  std::string solvers;
  std::set<std::string> models;
  for (const auto& s : spec.solvers()) {
    solvers += (solvers.empty() ? "" : ",") + s.name();
    if (!s.model_hash().empty()) models.insert(s.model_hash());
  }
  std::string model_hash;
  for (const auto& m : models) model_hash += (model_hash.empty() ? "" : ",") + m;
  auto st = db.prepare(
      "INSERT OR REPLACE INTO job_spec_columns(job_id, suite, horizon, time_limit_ms, solvers, model_hash, agents, seeds, "
      "maps, on_target, shard_size) VALUES(?,?,?,?,?,?,?,?,?,?,?)");
  st.bind(1, job_id).bind(2, spec.name()).bind(3, spec.horizon()).bind(4, spec.time_limit_ms()).bind(5, solvers);
  st.bind(6, model_hash).bind(7, comma_list(spec.agents())).bind(8, comma_list(spec.seeds())).bind(9, maps_of(spec));
  st.bind(10, spec.on_target_finish() ? "finish" : "nothing").bind(11, spec.shard_size());
  st.run();
}

void backfill_job_spec_columns(Database& db) {
  std::vector<std::pair<int64_t, v1::JobSpec>> missing;
  {
    auto st = db.prepare("SELECT id, spec FROM jobs WHERE id NOT IN (SELECT job_id FROM job_spec_columns)");
    while (st.step()) {
      v1::JobSpec spec;
      if (spec.ParseFromString(st.text(1))) missing.emplace_back(st.int64(0), std::move(spec));
    }
  }
  if (missing.empty()) return;
  Transaction tx(db);
  for (const auto& [id, spec] : missing) insert_job_spec_columns(db, id, spec);
  tx.commit();
}

}  // namespace mapfw::storage
