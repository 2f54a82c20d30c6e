// Shard and Arrow files behind one block interface; see row_files.hpp.
#include "mapfw/train/row_files.hpp"

#include <algorithm>
#include <filesystem>

#include "mapfw/arrow/trainer_schemas.hpp"
#include "mapfw/core/errors.hpp"

namespace mapfw::train {

namespace fs = std::filesystem;

namespace {

class ShardFile : public RowFile {
 public:
  explicit ShardFile(const std::string& path) : reader_(path) {}
  const std::string& path() const override { return reader_.path(); }
  size_t blocks() const override { return reader_.blocks(); }
  uint64_t block_size(size_t b) const override {
    const uint64_t first = static_cast<uint64_t>(b) * reader_.block_rows();
    return std::min<uint64_t>(reader_.block_rows(), reader_.rows() - first);
  }
  tokens::ShardRows read_block(size_t b) const override { return reader_.read_block(b); }
  bool is_arrow() const override { return false; }

 private:
  tokens::ShardReader reader_;
};

class ArrowFile : public RowFile {
 public:
  explicit ArrowFile(const std::string& path) : file_(path) {}
  const std::string& path() const override { return file_.path(); }
  size_t blocks() const override { return file_.batches(); }
  uint64_t block_size(size_t b) const override { return file_.batch_rows(b); }
  tokens::ShardRows read_block(size_t b) const override { return file_.read_batch(b); }
  bool is_arrow() const override { return true; }

 private:
  arrow::WorldArrowFile file_;
};

std::vector<std::string> sorted_files(const fs::path& dir, const std::string& extension) {
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && entry.path().extension() == extension) files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

std::vector<std::unique_ptr<RowFile>> open_row_files(const std::vector<std::string>& paths, arrow::Split split) {
  std::vector<std::unique_ptr<RowFile>> files;
  const auto add_arrow = [&](const std::vector<std::string>& names) {
    for (const auto& f : names) files.push_back(std::make_unique<ArrowFile>(f));
  };
  for (const auto& path : paths) {
    if (fs::is_directory(path)) {
      const auto shards = sorted_files(path, ".mapfw");
      for (const auto& f : shards) files.push_back(std::make_unique<ShardFile>(f));
      const bool has_arrow = fs::exists(fs::path(path) / "train.json") || fs::exists(fs::path(path) / "val.json") ||
                             !sorted_files(path, ".arrow").empty();
      if (has_arrow) add_arrow(arrow::world_arrow_files(path, split));
      if (shards.empty() && !has_arrow)
        throw InputError(path, 0, "folder holds no .mapfw shard files, no train.json or val.json and no .arrow files");
    } else if (!fs::exists(path)) {
      throw InputError(path, 0, "no such shard file, Arrow dataset or folder");
    } else if (const auto ext = fs::path(path).extension(); ext == ".arrow" || ext == ".json") {
      add_arrow(arrow::world_arrow_files(path, split));
    } else {
      files.push_back(std::make_unique<ShardFile>(path));
    }
  }
  return files;
}

}  // namespace mapfw::train
