// Seeded, restartable reading of stored row files (shards, Arrow), block by block.
#include "mapfw/train/shard_source.hpp"

#include <algorithm>
#include <numeric>

#include "mapfw/core/errors.hpp"

namespace mapfw::train {

ShardRowSource::ShardRowSource(const std::vector<std::string>& paths, uint64_t seed, uint64_t window_rows,
                               arrow::Split split)
    : files_(open_row_files(paths, split)), seed_(seed), window_rows_(window_rows) {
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
  window_first_ = 0;
  row_in_window_ = 0;
  loaded_ = false;
}

size_t ShardRowSource::window_end(size_t first) const {
  uint64_t rows = blocks_[order_[first]].rows;
  size_t end = first + 1;
  while (end < order_.size() && rows + blocks_[order_[end]].rows <= window_rows_) rows += blocks_[order_[end++]].rows;
  return end;
}

void ShardRowSource::load_window() {
  const size_t end = window_end(window_first_);
  window_blocks_.resize(end - window_first_);
  row_order_.clear();
  for (size_t slot = 0; slot < window_blocks_.size(); ++slot) {
    const auto& ref = blocks_[order_[window_first_ + slot]];
    window_blocks_[slot] = files_[ref.file]->read_block(ref.block);  // CRC or value ranges checked by the reader
    if (window_blocks_[slot].size() != ref.rows) {
      throw InputError(files_[ref.file]->path(), 0,
                       "block " + std::to_string(ref.block) + " holds " + std::to_string(window_blocks_[slot].size()) +
                           " rows, the index says " + std::to_string(ref.rows));
    }
    for (uint64_t r = 0; r < ref.rows; ++r) row_order_.push_back(uint64_t{slot} << 32 | r);
  }
  Rng rng(Rng::derive(Rng::derive(seed_, epoch_), window_first_));
  rng.shuffle(row_order_);
  loaded_ = true;
}

void ShardRowSource::next(std::span<Row> out) {
  for (auto& row : out) {
    if (window_first_ == order_.size()) enter_epoch(epoch_ + 1);
    if (!loaded_) load_window();
    const uint64_t code = row_order_[row_in_window_];
    const auto& block = window_blocks_[code >> 32];
    const auto r = static_cast<size_t>(code & 0xffffffffu);
    const auto obs = block.obs_row(r), next = block.next_row(r);
    std::copy(obs.begin(), obs.end(), row.obs.begin());
    std::copy(next.begin(), next.end(), row.next.begin());
    row.action = block.action[r];
    if (++row_in_window_ == row_order_.size()) {
      window_first_ = window_end(window_first_);
      row_in_window_ = 0;
      loaded_ = false;
    }
  }
}

void ShardRowSource::restart_at(uint64_t rows_consumed) {
  enter_epoch(rows_consumed / total_rows_);
  uint64_t left = rows_consumed % total_rows_;
  while (true) {
    const size_t end = window_end(window_first_);
    uint64_t rows = 0;
    for (size_t i = window_first_; i < end; ++i) rows += blocks_[order_[i]].rows;
    if (left < rows) break;
    left -= rows;
    window_first_ = end;
  }
  row_in_window_ = left;
}

std::string ShardRowSource::describe() const {
  size_t arrow = 0;
  for (const auto& f : files_) arrow += f->is_arrow();
  std::string s = std::to_string(files_.size() - arrow) + " shard file(s), ";
  if (arrow) s += std::to_string(arrow) + " Arrow file(s), ";
  return s + std::to_string(total_rows_) + " rows";
}

}  // namespace mapfw::train
