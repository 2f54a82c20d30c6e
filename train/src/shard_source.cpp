// Seeded, restartable reading of stored row files (shards, Arrow), block by block.
#include "mapfw/train/shard_source.hpp"

#include <algorithm>
#include <numeric>

#include "mapfw/core/errors.hpp"

namespace mapfw::train {

ShardRowSource::ShardRowSource(const std::vector<std::string>& paths, uint64_t seed)
    : files_(open_row_files(paths)), seed_(seed) {
  for (size_t f = 0; f < files_.size(); ++f) {
    for (size_t b = 0; b < files_[f]->blocks(); ++b) {
      const uint64_t rows = files_[f]->block_size(b);
      if (rows > 0) blocks_.push_back({f, b, rows});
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
  block_rows_ = files_[ref.file]->read_block(ref.block);  // CRC or value ranges checked by the reader
  if (block_rows_.size() != ref.rows) {
    throw InputError(files_[ref.file]->path(), 0,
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
  size_t arrow = 0;
  for (const auto& f : files_) arrow += f->is_arrow();
  std::string s = std::to_string(files_.size() - arrow) + " shard file(s), ";
  if (arrow) s += std::to_string(arrow) + " Arrow file(s), ";
  return s + std::to_string(total_rows_) + " rows";
}

}  // namespace mapfw::train
