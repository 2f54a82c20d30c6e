// Seeded, restartable reading of shard files, block by block.
#include "mapfw/train/shard_source.hpp"

#include <algorithm>
#include <filesystem>
#include <numeric>

#include "mapfw/core/errors.hpp"

namespace mapfw::train {

namespace fs = std::filesystem;

std::vector<std::string> expand_shard_paths(const std::vector<std::string>& paths) {
  std::vector<std::string> files;
  for (const auto& path : paths) {
    if (fs::is_directory(path)) {
      std::vector<std::string> inside;
      for (const auto& entry : fs::directory_iterator(path)) {
        if (entry.is_regular_file() && entry.path().extension() == ".mapfw") inside.push_back(entry.path().string());
      }
      if (inside.empty()) throw InputError(path, 0, "folder holds no .mapfw shard files");
      std::sort(inside.begin(), inside.end());
      files.insert(files.end(), inside.begin(), inside.end());
    } else if (fs::exists(path)) {
      files.push_back(path);
    } else {
      throw InputError(path, 0, "no such shard file or folder");
    }
  }
  return files;
}

ShardRowSource::ShardRowSource(const std::vector<std::string>& paths, uint64_t seed) : seed_(seed) {
  for (const auto& file : expand_shard_paths(paths)) {
    readers_.push_back(std::make_unique<tokens::ShardReader>(file));
    const auto& reader = *readers_.back();
    for (size_t b = 0; b < reader.blocks(); ++b) {
      const uint64_t first = static_cast<uint64_t>(b) * reader.block_rows();
      const uint64_t rows = std::min<uint64_t>(reader.block_rows(), reader.rows() - first);
      if (rows > 0) blocks_.push_back({readers_.size() - 1, b, rows});
      total_rows_ += rows;
    }
  }
  if (total_rows_ == 0) throw InputError(paths.empty() ? "--shards" : paths.front(), 0, "the shards hold no rows");
  enter_epoch(0);
}

void ShardRowSource::enter_epoch(uint64_t epoch) {
  epoch_ = epoch;
  order_.resize(blocks_.size());
  std::iota(order_.begin(), order_.end(), size_t{0});
  Rng rng(Rng::derive(seed_, epoch));
  rng.shuffle(order_);
  order_pos_ = 0;
  row_in_block_ = 0;
  loaded_ = false;
}

void ShardRowSource::load_block() {
  const auto& ref = blocks_[order_[order_pos_]];
  block_rows_ = readers_[ref.file]->read_block(ref.block);  // CRC and content checked by the reader
  if (block_rows_.size() != ref.rows) {
    throw InputError(readers_[ref.file]->path(), 0,
                     "block " + std::to_string(ref.block) + " holds " + std::to_string(block_rows_.size()) +
                         " rows, the index says " + std::to_string(ref.rows));
  }
  row_order_.resize(ref.rows);
  std::iota(row_order_.begin(), row_order_.end(), 0u);
  Rng rng(Rng::derive(Rng::derive(seed_, epoch_), order_[order_pos_]));
  rng.shuffle(row_order_);
  loaded_ = true;
}

void ShardRowSource::next(std::span<Row> out) {
  for (auto& row : out) {
    if (order_pos_ == order_.size()) enter_epoch(epoch_ + 1);
    if (!loaded_) load_block();
    const uint32_t r = row_order_[row_in_block_];
    const auto obs = block_rows_.obs_row(r), next = block_rows_.next_row(r);
    std::copy(obs.begin(), obs.end(), row.obs.begin());
    std::copy(next.begin(), next.end(), row.next.begin());
    row.action = block_rows_.action[r];
    if (++row_in_block_ == row_order_.size()) {
      ++order_pos_;
      row_in_block_ = 0;
      loaded_ = false;
    }
  }
}

void ShardRowSource::restart_at(uint64_t rows_consumed) {
  enter_epoch(rows_consumed / total_rows_);
  uint64_t left = rows_consumed % total_rows_;
  while (left >= blocks_[order_[order_pos_]].rows) {
    left -= blocks_[order_[order_pos_]].rows;
    ++order_pos_;
  }
  row_in_block_ = left;
}

std::string ShardRowSource::describe() const {
  return std::to_string(readers_.size()) + " shard file(s), " + std::to_string(total_rows_) + " rows";
}

}  // namespace mapfw::train
