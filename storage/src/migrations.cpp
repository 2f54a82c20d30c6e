#include "mapfw/storage/migrations.hpp"

#include <stdexcept>

namespace mapfw::storage {

// Append only: a released migration is never edited, a change is a new one.
const std::vector<Migration>& migrations() {
  static const std::vector<Migration> all = {
      {1, "jobs, shards, attempts, workers, episodes, shard files, models", R"sql(
CREATE TABLE jobs(
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL,
  kind INTEGER NOT NULL,
  state INTEGER NOT NULL,
  family TEXT NOT NULL,
  spec BLOB NOT NULL,            -- serialised mapfw.v1.JobSpec (with defaults)
  shards INTEGER NOT NULL,
  episodes INTEGER NOT NULL,
  max_attempts INTEGER NOT NULL,
  created_ms INTEGER NOT NULL,
  started_ms INTEGER,
  finished_ms INTEGER);
CREATE TABLE shards(
  job_id INTEGER NOT NULL REFERENCES jobs(id),
  shard_index INTEGER NOT NULL,
  first_episode INTEGER NOT NULL,
  episode_count INTEGER NOT NULL,
  state INTEGER NOT NULL,
  attempts INTEGER NOT NULL DEFAULT 0,   -- leases handed out so far (the current attempt number)
  failures INTEGER NOT NULL DEFAULT 0,   -- failed or expired attempts
  worker_id INTEGER,
  lease_expires_ms INTEGER,
  completed_attempt INTEGER,
  completed_ms INTEGER,
  PRIMARY KEY(job_id, shard_index));
CREATE INDEX shards_by_state ON shards(state, job_id, shard_index);
CREATE TABLE attempts(
  job_id INTEGER NOT NULL,
  shard_index INTEGER NOT NULL,
  attempt INTEGER NOT NULL,
  worker_id INTEGER NOT NULL,
  started_ms INTEGER NOT NULL,
  ended_ms INTEGER,
  outcome TEXT NOT NULL DEFAULT 'running',  -- running, completed, failed, expired, returned, cancelled, superseded
  error TEXT,
  PRIMARY KEY(job_id, shard_index, attempt));
CREATE TABLE workers(
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL,
  threads INTEGER NOT NULL,
  registered_ms INTEGER NOT NULL,
  last_heartbeat_ms INTEGER NOT NULL);
CREATE TABLE episodes(
  job_id INTEGER NOT NULL,
  episode_index INTEGER NOT NULL,
  shard_index INTEGER NOT NULL,
  attempt INTEGER NOT NULL,
  worker_id INTEGER NOT NULL,
  solver TEXT NOT NULL,
  model_hash TEXT NOT NULL,
  family TEXT NOT NULL,
  map_name TEXT NOT NULL,
  map_hash TEXT NOT NULL,
  agents INTEGER NOT NULL,
  seed INTEGER NOT NULL,
  csr REAL NOT NULL,
  isr REAL NOT NULL,
  soc INTEGER NOT NULL,
  makespan INTEGER NOT NULL,
  steps INTEGER NOT NULL,
  wall_ms REAL NOT NULL,
  PRIMARY KEY(job_id, episode_index));
CREATE TABLE shard_files(
  job_id INTEGER NOT NULL,
  shard_index INTEGER NOT NULL,
  name TEXT NOT NULL,
  path TEXT NOT NULL,             -- relative to the database's files folder
  size INTEGER NOT NULL,
  sha256 TEXT NOT NULL,
  PRIMARY KEY(job_id, shard_index));
CREATE TABLE models(
  sha256 TEXT PRIMARY KEY,
  size INTEGER NOT NULL,
  data BLOB NOT NULL,
  created_ms INTEGER NOT NULL);
)sql"},
      {2, "rejected calls and dropped duplicates survive restarts (metrics)", R"sql(
CREATE TABLE counters(name TEXT PRIMARY KEY, value INTEGER NOT NULL);
CREATE INDEX episodes_by_group ON episodes(job_id, family, solver, agents);
)sql"},
      {3, "episodes name the draws that built their instance; older rows used our own shuffle", R"sql(
ALTER TABLE episodes ADD COLUMN instance_scheme TEXT NOT NULL DEFAULT 'mapfw-xoshiro';
)sql"},
      {4, "metric aggregates kept up to date, so a scrape reads a few rows, not every episode", R"sql(
CREATE TABLE episode_groups(
  job_id INTEGER NOT NULL,
  family TEXT NOT NULL,
  solver TEXT NOT NULL,
  agents INTEGER NOT NULL,
  instance_scheme TEXT NOT NULL,
  episodes INTEGER NOT NULL,
  csr_sum REAL NOT NULL,
  isr_sum REAL NOT NULL,
  PRIMARY KEY(job_id, family, solver, agents, instance_scheme));
INSERT INTO episode_groups
  SELECT job_id, family, solver, agents, instance_scheme, COUNT(*), SUM(csr), SUM(isr) FROM episodes
  GROUP BY job_id, family, solver, agents, instance_scheme;
)sql"},
      {5, "the metric aggregates name the model, so success rates are labelled with it", R"sql(
CREATE TABLE episode_groups_v5(
  job_id INTEGER NOT NULL,
  family TEXT NOT NULL,
  solver TEXT NOT NULL,
  model_hash TEXT NOT NULL,
  agents INTEGER NOT NULL,
  instance_scheme TEXT NOT NULL,
  episodes INTEGER NOT NULL,
  csr_sum REAL NOT NULL,
  isr_sum REAL NOT NULL,
  PRIMARY KEY(job_id, family, solver, model_hash, agents, instance_scheme));
INSERT INTO episode_groups_v5
  SELECT job_id, family, solver, model_hash, agents, instance_scheme, COUNT(*), SUM(csr), SUM(isr) FROM episodes
  GROUP BY job_id, family, solver, model_hash, agents, instance_scheme;
DROP TABLE episode_groups;
ALTER TABLE episode_groups_v5 RENAME TO episode_groups;
)sql"},
  };
  return all;
}

int latest_schema_version() { return migrations().back().version; }

int schema_version(Database& db) {
  auto st = db.prepare("PRAGMA user_version");
  st.step();
  return static_cast<int>(st.int64(0));
}

void migrate(Database& db, int target) {
  if (target < 0) target = latest_schema_version();
  const int current = schema_version(db);
  if (current > latest_schema_version())
    throw std::runtime_error(db.path() + ": schema version " + std::to_string(current) +
                             " is newer than this build knows (" + std::to_string(latest_schema_version()) +
                             "); use a newer mapfw");
  for (const auto& m : migrations()) {
    if (m.version <= current || m.version > target) continue;
    Transaction tx(db);
    db.exec(m.sql);
    db.exec("PRAGMA user_version=" + std::to_string(m.version));
    tx.commit();
  }
}

}  // namespace mapfw::storage
