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
      {6, "the results as people query them: a job's spec as columns, views with states and kinds as words", R"sql(
CREATE TABLE job_spec_columns(
  job_id INTEGER PRIMARY KEY REFERENCES jobs(id),
  suite TEXT NOT NULL,           -- the job's name: the suite of `mapfw eval` (or the family)
  horizon INTEGER NOT NULL,      -- max episode steps
  time_limit_ms INTEGER NOT NULL,-- the planning budget per instance (0: the solvers' default)
  solvers TEXT NOT NULL,         -- comma list, in the spec's order
  model_hash TEXT NOT NULL,      -- the model(s) its MAPF-World solvers ran (comma list; '' for none)
  agents TEXT NOT NULL,          -- comma list
  seeds TEXT NOT NULL,           -- comma list
  maps TEXT NOT NULL,            -- 'generated random x16 from seed 0' or 'files NAME: a.map, b.map'
  on_target TEXT NOT NULL,       -- 'nothing' or 'finish'
  shard_size INTEGER NOT NULL);
CREATE VIEW jobs_v AS
  SELECT j.id AS job_id, j.name AS name,
         CASE j.kind WHEN 1 THEN 'eval' WHEN 2 THEN 'datagen' ELSE 'unknown' END AS kind,
         CASE j.state WHEN 1 THEN 'queued' WHEN 2 THEN 'running' WHEN 3 THEN 'done' WHEN 4 THEN 'failed'
                      WHEN 5 THEN 'cancelled' ELSE 'unknown' END AS state,
         j.family AS family, c.suite AS suite, c.horizon AS horizon, c.time_limit_ms AS time_limit_ms,
         c.solvers AS solvers, c.model_hash AS model_hash, c.agents AS agents, c.seeds AS seeds, c.maps AS maps,
         c.on_target AS on_target, j.shards AS shards, j.episodes AS episodes,
         (SELECT COUNT(*) FROM episodes e WHERE e.job_id = j.id) AS episodes_stored,
         datetime(j.created_ms / 1000, 'unixepoch') AS created_utc,
         datetime(j.started_ms / 1000, 'unixepoch') AS started_utc,
         datetime(j.finished_ms / 1000, 'unixepoch') AS finished_utc,
         (j.finished_ms - j.started_ms) / 1000.0 AS run_s
  FROM jobs j LEFT JOIN job_spec_columns c ON c.job_id = j.id;
CREATE VIEW episodes_v AS
  SELECT e.job_id AS job_id, v.state AS job_state, v.suite AS suite, e.family AS family, e.solver AS solver,
         e.model_hash AS model_hash, e.map_name AS map_name, e.map_hash AS map_hash, e.agents AS agents,
         e.seed AS seed, v.horizon AS horizon, v.time_limit_ms AS time_limit_ms, e.instance_scheme AS instance_scheme,
         e.csr AS csr, e.isr AS isr, e.csr = 1.0 AS solved, e.soc AS soc, e.makespan AS makespan, e.steps AS steps,
         e.wall_ms AS wall_ms, e.episode_index AS episode_index, e.shard_index AS shard_index, e.worker_id AS worker_id
  FROM episodes e JOIN jobs_v v ON v.job_id = e.job_id;
)sql"},
      {7, "job status in constant time: shard counts per job and state kept by triggers, files per job, recent errors indexed", R"sql(
CREATE TABLE job_shard_counts(
  job_id INTEGER NOT NULL,
  state INTEGER NOT NULL,
  shards INTEGER NOT NULL,
  episodes INTEGER NOT NULL,
  PRIMARY KEY(job_id, state));
INSERT INTO job_shard_counts SELECT job_id, state, COUNT(*), SUM(episode_count) FROM shards GROUP BY job_id, state;
CREATE TRIGGER job_shard_counts_insert AFTER INSERT ON shards BEGIN
  INSERT INTO job_shard_counts VALUES(NEW.job_id, NEW.state, 1, NEW.episode_count)
    ON CONFLICT(job_id, state) DO UPDATE SET shards=shards+1, episodes=episodes+excluded.episodes;
END;
CREATE TRIGGER job_shard_counts_update AFTER UPDATE OF state ON shards WHEN OLD.state<>NEW.state BEGIN
  UPDATE job_shard_counts SET shards=shards-1, episodes=episodes-OLD.episode_count
    WHERE job_id=OLD.job_id AND state=OLD.state;
  INSERT INTO job_shard_counts VALUES(NEW.job_id, NEW.state, 1, NEW.episode_count)
    ON CONFLICT(job_id, state) DO UPDATE SET shards=shards+1, episodes=episodes+excluded.episodes;
END;
CREATE TRIGGER job_shard_counts_delete AFTER DELETE ON shards BEGIN
  UPDATE job_shard_counts SET shards=shards-1, episodes=episodes-OLD.episode_count
    WHERE job_id=OLD.job_id AND state=OLD.state;
END;
CREATE TABLE job_file_counts(job_id INTEGER PRIMARY KEY, files INTEGER NOT NULL);
INSERT INTO job_file_counts SELECT job_id, COUNT(*) FROM shard_files GROUP BY job_id;
CREATE TRIGGER job_file_counts_insert AFTER INSERT ON shard_files BEGIN
  INSERT INTO job_file_counts VALUES(NEW.job_id, 1) ON CONFLICT(job_id) DO UPDATE SET files=files+1;
END;
CREATE TRIGGER job_file_counts_delete AFTER DELETE ON shard_files BEGIN
  UPDATE job_file_counts SET files=files-1 WHERE job_id=OLD.job_id;
END;
CREATE INDEX attempts_errors ON attempts(job_id, ended_ms) WHERE error IS NOT NULL;
)sql"},
      {8, "models kept as files beside the database, not as values in it", R"sql(
-- The model itself is the file models/<sha256> in the store's files folder, written whole
-- (fsync, rename) before its row goes in. An upload then holds one chunk in memory, where a
-- value in the database took the whole model (SQLite builds a record of zeroblob(n) that is
-- not its last column in memory). Models stored in the models table by an older coordinator
-- are moved out when the store opens (Store::move_models_to_files).
CREATE TABLE model_files(
  sha256 TEXT PRIMARY KEY,
  size INTEGER NOT NULL,
  created_ms INTEGER NOT NULL);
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
