// Uploaded models are files beside the store (migration 8), on a real SQLite file: an upload is
// written and hashed a chunk at a time into a temporary file that only a finished upload turns
// into models/<sha256>; one dropped halfway, or left by a process that ended, leaves nothing;
// models an older store kept inside the database move out to files when it opens.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "mapfw/core/sha256.hpp"
#include "mapfw/storage/migrations.hpp"
#include "mapfw/storage/sqlite.hpp"
#include "mapfw/storage/store.hpp"
#include "store_test_util.hpp"

namespace {

using mapfw::storage::Database;
using mapfw::storage::ModelUpload;
using mapfw::storage::Store;

std::string fresh_db(const std::string& name) { return mapfw::test::fresh_db_path("store-models", name); }

std::string model_bytes(size_t size) {
  std::string data(size, '\0');
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<char>(i * 7 + i / 4096);
  return data;
}

std::vector<std::string> names_in(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string read_whole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

void upload_in_chunks(ModelUpload& upload, const std::string& data) {
  for (size_t at = 0; at < data.size(); at += 1 << 20) upload.add(std::string_view(data).substr(at, 1 << 20));
}

TEST(StoreModels, AnUploadBecomesAFileNamedByItsHashOnlyWhenAdded) {
  Store store(fresh_db("upload"));
  const std::string data = model_bytes((3 << 20) + 17);
  const std::string sha = mapfw::sha256_hex(data);
  {
    ModelUpload upload(store.models_dir());
    upload_in_chunks(upload, data);
    EXPECT_EQ(upload.size(), static_cast<int64_t>(data.size()));
    // In progress: one temporary file, no model.
    const auto names = names_in(store.models_dir());
    ASSERT_EQ(names.size(), 1u);
    EXPECT_EQ(names[0].rfind("incoming.tmp.", 0), 0u) << names[0];
    EXPECT_FALSE(store.has_model(sha));
    EXPECT_EQ(upload.sha256(), sha);
    store.add_model(upload, 1000);
  }
  EXPECT_EQ(names_in(store.models_dir()), std::vector<std::string>{sha});
  EXPECT_TRUE(store.has_model(sha));
  const auto stored = store.model_file(sha);
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->path, store.models_dir() + "/" + sha);
  EXPECT_EQ(stored->size, static_cast<int64_t>(data.size()));
  EXPECT_EQ(read_whole(stored->path), data);
  EXPECT_EQ(store.model(sha), data);
  EXPECT_FALSE(store.model_file(std::string(64, '0')));
  EXPECT_FALSE(store.model_file("../" + sha));  // only a stored name becomes a path
}

TEST(StoreModels, AnUploadDroppedBeforeItIsAddedLeavesNothing) {
  Store store(fresh_db("dropped"));
  {
    ModelUpload upload(store.models_dir());
    upload_in_chunks(upload, model_bytes(2 << 20));
  }  // refused, failed or cancelled: never added
  EXPECT_TRUE(names_in(store.models_dir()).empty());
}

TEST(StoreModels, TheSameModelTwiceKeepsTheFirst) {
  Store store(fresh_db("twice"));
  const std::string data = model_bytes(1 << 20);
  for (int k = 0; k < 2; ++k) {
    ModelUpload upload(store.models_dir());
    upload.add(data);
    store.add_model(upload, 1000 + k);
  }
  const std::string sha = mapfw::sha256_hex(data);
  EXPECT_EQ(names_in(store.models_dir()), std::vector<std::string>{sha});
  Database db(store.path());
  auto st = db.prepare("SELECT COUNT(*), MIN(created_ms) FROM model_files");
  ASSERT_TRUE(st.step());
  EXPECT_EQ(st.int64(0), 1);
  EXPECT_EQ(st.int64(1), 1000);
}

TEST(StoreModels, UploadsLeftByAnEndedProcessAreRemovedOnOpen) {
  const std::string path = fresh_db("left");
  const std::string models = path + ".files/models";
  std::filesystem::create_directories(models);
  const pid_t child = fork();
  if (child == 0) _exit(0);
  ASSERT_GT(child, 0);
  int status = 0;
  waitpid(child, &status, 0);  // this pid's process has ended
  const std::string ended = "incoming.tmp." + std::to_string(child) + ".0";
  const std::string live = "incoming.tmp." + std::to_string(getpid()) + ".0";  // another user of the file, alive
  for (const auto& name : {ended, live}) std::ofstream(models + "/" + name) << "partial";
  Store store(path);
  EXPECT_EQ(names_in(models), std::vector<std::string>{live});
}

TEST(StoreModels, ModelsAnOlderStoreKeptInTheDatabaseMoveToFiles) {
  const std::string path = fresh_db("older");
  const std::string data = model_bytes((2 << 20) + 5);
  const std::string sha = mapfw::sha256_hex(data);
  {
    Database db(path);
    mapfw::storage::migrate(db, 7);  // models as values, as a coordinator before migration 8 kept them
    auto st = db.prepare("INSERT INTO models(sha256, size, data, created_ms) VALUES(?,?,?,?)");
    st.bind(1, sha).bind(2, static_cast<int64_t>(data.size())).bind_blob(3, data).bind(4, 500);
    st.run();
  }
  {
    Store store(path);
    EXPECT_TRUE(store.has_model(sha));
    EXPECT_EQ(store.model(sha), data);
    EXPECT_EQ(names_in(store.models_dir()), std::vector<std::string>{sha});
  }
  Database db(path);
  auto left = db.prepare("SELECT COUNT(*) FROM models");
  ASSERT_TRUE(left.step());
  EXPECT_EQ(left.int64(0), 0);  // moved, not copied: one place for each model
  auto moved = db.prepare("SELECT size, created_ms FROM model_files WHERE sha256=?");
  moved.bind(1, sha);
  ASSERT_TRUE(moved.step());
  EXPECT_EQ(moved.int64(0), static_cast<int64_t>(data.size()));
  EXPECT_EQ(moved.int64(1), 500);
}

}  // namespace
