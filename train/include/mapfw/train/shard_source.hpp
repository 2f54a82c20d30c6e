#pragma once
// Training rows from stored files (our shards, docs/shards.md, or MAPF-World Arrow
// datasets, docs/interop.md; see row_files.hpp), in a seeded order. Every epoch
// shuffles the blocks of all files; consecutive blocks of that order form windows
// of up to `window_rows` rows, and the rows of a window are shuffled together.
// A block holds the rows of a few episodes (a shard writes its episodes in order),
// so shuffling inside one block only would feed a run hundreds of consecutive
// batches from the same three or four maps; a window mixes dozens of shards.
// Only the current window is in memory.
#include <memory>
#include <string>
#include <vector>

#include "mapfw/tokens/shard.hpp"
#include "mapfw/train/row_files.hpp"
#include "mapfw/train/rows.hpp"

namespace mapfw::train {

// 262,144 rows: about 135 MB of observations (o_t and o_{t+1}), 32 blocks of our shards.
inline constexpr uint64_t kDefaultShuffleWindowRows = uint64_t{1} << 18;

class ShardRowSource : public RowSource {
 public:
  // Opens (and checks the headers of) every file open_row_files finds; throws mapfw::InputError.
  // A window always holds at least one whole block, whatever `window_rows` says.
  // Arrow datasets are read as `split` (held-out rows: arrow::Split::Val).
  ShardRowSource(const std::vector<std::string>& paths, uint64_t seed,
                 uint64_t window_rows = kDefaultShuffleWindowRows, arrow::Split split = arrow::Split::Train);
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
  // The blocks of the epoch order from `first` that make up one window: [first, end).
  size_t window_end(size_t first) const;
  void load_window();

  std::vector<std::unique_ptr<RowFile>> files_;
  std::vector<BlockRef> blocks_;
  uint64_t seed_, window_rows_, total_rows_ = 0;
  // Position: epoch, index into the epoch's block order where the window starts, row inside the window.
  uint64_t epoch_ = 0;
  size_t window_first_ = 0;
  uint64_t row_in_window_ = 0;
  std::vector<size_t> order_;  // block order of the current epoch
  // The current window: its blocks, and its rows' shuffled order as (block slot << 32 | row).
  std::vector<tokens::ShardRows> window_blocks_;
  std::vector<uint64_t> row_order_;
  bool loaded_ = false;
};

}  // namespace mapfw::train
