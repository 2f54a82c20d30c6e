// A datagen job end to end over loopback: `mapfw serve` and two `mapfw work`
// processes, LaCAM* expert data for every instance, each shard file streamed to
// the coordinator and stored with its SHA-256, then read back with the tokens
// layer's strict reader: every instance of the job is in exactly one file, and
// the rows are exactly agents x steps per solved episode. The workers write the
// files in memory: the stored bytes are what a ShardWriter writes for the same
// episodes and rows, and no worker leaves a scratch folder behind.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <set>

#include "mapfw/client/client.hpp"
#include "mapfw/core/sha256.hpp"
#include "mapfw/proto/security.hpp"
#include "mapfw/storage/sqlite.hpp"
#include "mapfw/storage/store.hpp"
#include "mapfw/tokens/shard.hpp"
#include "process.hpp"

namespace {

using mapfw::test::Process;

TEST(DatagenThroughService, ShardFilesArriveWholeWithTheirHashAndEveryInstanceOnce) {
  unsetenv("MAPFW_TOKEN");
  const auto dir = mapfw::test::scratch_dir("datagen-e2e");
  const std::string token_file = mapfw::test::write_token(dir), db = (dir / "coordinator.sqlite").string();
  Process serve({mapfw::test::mapfw_binary(), "serve", "--db", db, "--port", "0", "--metrics-port", "0", "--token-file",
                 token_file},
                (dir / "serve.log").string());
  const auto port = serve.wait_for("listening on 127\\.0\\.0\\.1:([0-9]+)");
  ASSERT_TRUE(port) << serve.output();
  const std::string address = "127.0.0.1:" + *port;
  std::vector<std::unique_ptr<Process>> workers;
  for (const char* name : {"a", "b"})
    workers.push_back(std::make_unique<Process>(
        std::vector<std::string>{mapfw::test::mapfw_binary(), "work", "--coordinator", address, "--token-file", token_file,
                                 "--name", name, "--cache-dir", (dir / name).string()},
        (dir / (std::string(name) + ".log")).string()));

  // 3 maps x 2 agent counts x 2 seeds = 12 instances in 4 shards, 0.2 s of LaCAM* each.
  auto [rc, out] = mapfw::test::run_command(
      {mapfw::test::mapfw_binary(), "submit", "--coordinator", address, "--token-file", token_file, "--kind", "datagen",
       "--family", "random", "--count", "3", "--agents", "6,12", "--seeds", "0-1", "--horizon", "64", "--shard-size", "3",
       "--time-limit-ms", "200", "--json"},
      dir / "submit.log");
  ASSERT_EQ(rc, 0) << out;
  const int64_t job = nlohmann::json::parse(out.substr(out.find('{')))["job_id"].get<int64_t>();
  auto [wrc, wout] = mapfw::test::run_command(
      {mapfw::test::mapfw_binary(), "watch", std::to_string(job), "--coordinator", address, "--token-file", token_file},
      dir / "watch.log", 120000);
  ASSERT_EQ(wrc, 0) << wout << serve.output() << workers[0]->output() << workers[1]->output();
  const auto status = mapfw::client::Client({address, "test-secret-token", {}, 10000}).get(job);
  EXPECT_EQ(status.shards_completed(), 4);
  EXPECT_EQ(status.shard_files(), 4);

  // The coordinator's file: one stored shard file per shard, whole and matching its hash.
  mapfw::storage::Store store(db);
  mapfw::storage::Database sql(db);
  std::set<std::string> instances;
  uint64_t rows = 0, expected_rows = 0;
  for (int shard = 0; shard < 4; ++shard) {
    const auto path = store.shard_file_path(job, shard);
    ASSERT_TRUE(path) << "shard " << shard;
    auto st = sql.prepare("SELECT sha256, size FROM shard_files WHERE job_id=? AND shard_index=?");
    st.bind(1, job).bind(2, shard);
    ASSERT_TRUE(st.step());
    const std::string bytes = mapfw::proto::read_file_bytes(*path);
    EXPECT_EQ(mapfw::sha256_hex(bytes), st.text(0)) << *path;
    EXPECT_EQ(static_cast<int64_t>(bytes.size()), st.int64(1));

    const mapfw::tokens::ShardReader reader(*path);  // strict: checks header, footer, index
    reader.verify();                                 // and every block's CRC and content
    EXPECT_EQ(reader.episodes().size(), 3u) << "every instance of this 3-episode shard was solved";
    for (const auto& e : reader.episodes()) {
      EXPECT_TRUE(instances.insert(e.instance).second) << e.instance << " in two shard files";
      expected_rows += static_cast<uint64_t>(e.agents) * e.steps;  // one row per agent per step
    }
    rows += reader.rows();
    const mapfw::tokens::ShardRows all = reader.read_all();
    EXPECT_EQ(all.size(), reader.rows());

    // The same episodes and rows through a ShardWriter (the writer `mapfw dataset` puts its
    // files through) give these bytes exactly: the worker's in-memory shard is that format.
    std::string rewritten;
    mapfw::tokens::ShardWriter writer(&rewritten);
    for (const auto& e : reader.episodes()) writer.add_episode(e);
    writer.add_rows(all);
    writer.close();
    EXPECT_EQ(rewritten, bytes) << *path;
  }
  // The shards were generated in memory: the workers' cache folders got no datagen scratch.
  for (const char* name : {"a", "b"}) EXPECT_FALSE(std::filesystem::exists(dir / name / "datagen")) << name;
  EXPECT_EQ(instances.size(), 12u);
  EXPECT_GT(rows, 0u);
  EXPECT_EQ(rows, expected_rows);
  std::cerr << "datagen job " << job << ": " << rows << " rows from " << instances.size() << " instances\n";
}

}  // namespace
