// The one conversion between the protocol's result rows and the eval layer's episode
// records (mapfw/proto/episode_row.hpp): every field both ways, and what cannot travel.
#include <gtest/gtest.h>

#include <stdexcept>

#include "mapfw/proto/episode_row.hpp"

namespace {

namespace v1 = mapfw::v1;

// A record with every field set to a value no default has.
mapfw::eval::SuiteRecord full_record() {
  mapfw::eval::SuiteRecord r;
  r.suite = "quick";
  r.family = "mazes";
  auto& e = r.episode;
  e.solver = "mapfw-slow2";
  e.model_hash = std::string(64, 'a');
  e.map_name = "maze-17, \"odd\"";
  e.map_hash = 0x0123456789abcdefULL;
  e.agents = 24;
  e.seed = 18446744073709551615ULL;  // the largest seed
  e.max_steps = 96;
  e.instance_scheme = "some-scheme";
  e.metrics.csr = 1.0;
  e.metrics.isr = 0.625;
  e.metrics.soc = 1234567;
  e.metrics.makespan = 91;
  e.metrics.steps = 95;
  e.metrics.wall_ms = 12.375;
  return r;
}

TEST(EpisodeRow, EveryFieldOfARecordRoundTrips) {
  const auto record = full_record();
  const v1::EpisodeRow row = mapfw::proto::to_episode_row(record, 41, 7);
  EXPECT_EQ(row.episode_index(), 41);
  EXPECT_EQ(row.shard_index(), 7);
  EXPECT_EQ(row.map_hash(), "0123456789abcdef");
  EXPECT_EQ(row.family(), "mazes");
  // max_steps and suite are the job's (horizon, name): given back by the reader.
  const auto back = mapfw::proto::to_suite_record(row, record.suite, record.episode.max_steps);
  const auto &a = record.episode, &b = back.episode;
  EXPECT_EQ(back.suite, record.suite);
  EXPECT_EQ(back.family, record.family);
  EXPECT_EQ(b.solver, a.solver);
  EXPECT_EQ(b.model_hash, a.model_hash);
  EXPECT_EQ(b.map_name, a.map_name);
  EXPECT_EQ(b.map_hash, a.map_hash);
  EXPECT_EQ(b.agents, a.agents);
  EXPECT_EQ(b.seed, a.seed);
  EXPECT_EQ(b.max_steps, a.max_steps);
  EXPECT_EQ(b.instance_scheme, a.instance_scheme);
  EXPECT_EQ(b.metrics.csr, a.metrics.csr);
  EXPECT_EQ(b.metrics.isr, a.metrics.isr);
  EXPECT_EQ(b.metrics.soc, a.metrics.soc);
  EXPECT_EQ(b.metrics.makespan, a.metrics.makespan);
  EXPECT_EQ(b.metrics.steps, a.metrics.steps);
  EXPECT_EQ(b.metrics.wall_ms, a.metrics.wall_ms);
  EXPECT_EQ(b.error, "");
  // ...and the row again, byte for byte.
  EXPECT_EQ(mapfw::proto::to_episode_row(back, 41, 7).SerializeAsString(), row.SerializeAsString());
}

TEST(EpisodeRow, ARowWithoutSchemeIsTheLegacyScheme) {
  v1::EpisodeRow row = mapfw::proto::to_episode_row(full_record(), 0, 0);
  row.clear_instance_scheme();
  row.clear_map_hash();
  const auto e = mapfw::proto::to_episode_record(row, 64);
  EXPECT_EQ(e.instance_scheme, mapfw::kLegacyInstanceScheme);
  EXPECT_EQ(e.map_hash, 0u);
  EXPECT_EQ(e.max_steps, 64);
}

TEST(EpisodeRow, AnEpisodeThatDidNotRunIsNoRow) {
  auto record = full_record();
  record.episode.error = "32 agents do not fit";
  try {
    mapfw::proto::to_episode_row(record, 5, 0);
    ADD_FAILURE() << "a record with an error became a row";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("episode 5: 32 agents do not fit"), std::string::npos) << e.what();
  }
}

}  // namespace
