#pragma once
// A fresh SQLite path for a store test: under the build tree's scratch folder, with any
// file an earlier run left there removed (the database, its WAL and shared-memory files,
// and the `.files` folder of shard files and models beside it).
#include <filesystem>
#include <string>

namespace mapfw::test {

inline std::string fresh_db_path(const std::string& folder, const std::string& name) {
  const auto dir = std::filesystem::path(MAPFW_BINARY_DIR) / "test-scratch" / folder;
  std::filesystem::create_directories(dir);
  const auto path = dir / (name + ".sqlite");
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path.string() + suffix);
  std::filesystem::remove_all(path.string() + ".files");
  return path.string();
}

}  // namespace mapfw::test
