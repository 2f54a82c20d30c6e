#pragma once
// Training rows from stored files (our shards, docs/shards.md, or MAPF-World Arrow
// datasets, docs/interop.md; see row_files.hpp), in a seeded order: every epoch
// shuffles the blocks of all files, and the rows inside each block. Only one
// block is in memory at a time.
#include <memory>
#include <string>
#include <vector>

#include "mapfw/tokens/shard.hpp"
#include "mapfw/train/row_files.hpp"
#include "mapfw/train/rows.hpp"

namespace mapfw::train {

class ShardRowSource : public RowSource {
 public:
  // Opens (and checks the headers of) every file open_row_files finds; throws mapfw::InputError.
  ShardRowSource(const std::vector<std::string>& paths, uint64_t seed);
  void next(std::span<Row> out) override;
  void restart_at(uint64_t rows_consumed) override;
  std::string describe() const override;
  uint64_t rows() const { return total_rows_; }

 private:
  struct BlockRef {
    size_t file;
    size_t block;
    uint64_t rows;
  };
  void enter_epoch(uint64_t epoch);
  void load_block();

  std::vector<std::unique_ptr<RowFile>> files_;
  std::vector<BlockRef> blocks_;
  uint64_t seed_, total_rows_ = 0;
  // Position: epoch, index into the epoch's block order, row inside the block.
  uint64_t epoch_ = 0;
  size_t order_pos_ = 0;
  uint64_t row_in_block_ = 0;
  std::vector<size_t> order_;     // block order of the current epoch
  tokens::ShardRows block_rows_;  // the current block
  std::vector<uint32_t> row_order_;
  bool loaded_ = false;
};

}  // namespace mapfw::train
