#pragma once
// Files of stored training rows, read one block at a time into the shard row
// type: our shards (.mapfw, docs/shards.md) and Arrow files of the MAPF-World
// release's schema (docs/interop.md, "Arrow datasets"), whose blocks are their
// record batches. ShardRowSource orders the blocks of any mix of them.
#include <memory>
#include <string>
#include <vector>

#include "mapfw/arrow/trainer_schemas.hpp"
#include "mapfw/tokens/shard.hpp"

namespace mapfw::train {

class RowFile {
 public:
  virtual ~RowFile() = default;
  virtual const std::string& path() const = 0;
  virtual size_t blocks() const = 0;
  virtual uint64_t block_size(size_t b) const = 0;
  // Checked rows of block b (CRC or value ranges); throws mapfw::InputError naming the file.
  virtual tokens::ShardRows read_block(size_t b) const = 0;
  virtual bool is_arrow() const = 0;
};

// Opens what `paths` name: shard files; .arrow files; release manifests (*.json,
// e.g. train.json); folders, meaning their *.mapfw shards plus either their
// train.json's files or, without one, their *.arrow files (name order).
// Arrow datasets are read as `split` (a manifest must declare it: arrow::world_arrow_files).
// Throws mapfw::InputError naming a path that does not exist or holds no rows.
std::vector<std::unique_ptr<RowFile>> open_row_files(const std::vector<std::string>& paths,
                                                     arrow::Split split = arrow::Split::Train);

}  // namespace mapfw::train
