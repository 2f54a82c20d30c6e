#pragma once
// Dataset shard files (docs/shards.md): rows (o_t, o_{t+1}, a_t) with their
// provenance, in CRC-checked column-major blocks, plus an episode table. The
// writer writes through mapfw::AtomicFile (temporary file, fsync, rename on
// close()), so a shard is either complete or absent, or into memory (a shard to
// send without a file); the reader rejects a truncated or
// corrupt file with an InputError naming the file and what is wrong.
#include <cstdint>
#include <fstream>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mapfw/core/atomic_file.hpp"
#include "mapfw/tokens/vocab.hpp"

namespace mapfw::tokens {

inline constexpr char kShardMagic[8] = {'M', 'A', 'P', 'F', 'W', 'S', 'H', 'D'};
inline constexpr char kShardEndMagic[8] = {'M', 'A', 'P', 'F', 'W', 'E', 'N', 'D'};
inline constexpr uint32_t kShardVersion = 1;
inline constexpr uint32_t kDefaultBlockRows = 8192;

// One solved, replayed expert episode the rows came from.
struct ShardEpisode {
  std::string instance;   // e.g. "random-seed-0007/a16/s3": map name, agents, instance seed
  std::string map_name;
  uint64_t map_hash = 0;  // Grid::hash()
  uint64_t seed = 0;      // instance seed
  uint32_t agents = 0;
  uint32_t steps = 0;     // plan length (rows per agent)
  int64_t soc = 0;        // sum of costs of the plan
  friend bool operator==(const ShardEpisode&, const ShardEpisode&) = default;
};

// Rows, column-major: obs and next_obs hold size()*256 tokens.
struct ShardRows {
  std::vector<uint8_t> obs, next_obs, action;
  std::vector<uint32_t> episode;        // index into the shard's episode table
  std::vector<uint16_t> agent, step;    // provenance: agent index and time step t of o_t
  size_t size() const { return action.size(); }
  void clear();
  void reserve(size_t rows);
  void add(std::span<const uint8_t> o, std::span<const uint8_t> next, uint8_t a, uint32_t episode_index,
           uint16_t agent_index, uint16_t t);
  void append(const ShardRows& other, uint32_t episode_offset = 0);
  std::span<const uint8_t> obs_row(size_t r) const { return {obs.data() + r * kSeqLen, kSeqLen}; }
  std::span<const uint8_t> next_row(size_t r) const { return {next_obs.data() + r * kSeqLen, kSeqLen}; }
};

class ShardWriter {
 public:
  // Writes to a temporary file beside `path` until close(). Throws mapfw::WriteError if it cannot be created.
  explicit ShardWriter(std::string path, uint32_t block_rows = kDefaultBlockRows);
  // Writes into `*bytes` (what it held is replaced), the same bytes a file would hold, complete
  // once close() returns.
  explicit ShardWriter(std::string* bytes, uint32_t block_rows = kDefaultBlockRows);
  ~ShardWriter();  // without close(): the temporary file is removed, `path` untouched
  ShardWriter(const ShardWriter&) = delete;
  ShardWriter& operator=(const ShardWriter&) = delete;

  uint32_t add_episode(const ShardEpisode& e);
  // Rows refer to episodes by the index add_episode returned.
  void add_row(std::span<const uint8_t> obs, std::span<const uint8_t> next, uint8_t action, uint32_t episode,
               uint16_t agent, uint16_t step);
  void add_rows(const ShardRows& rows);
  // Flushes the last block, writes the episode table, block index and footer,
  // and commits the file (fsync, rename to `path`, fsync of its folder).
  void close();
  uint64_t rows() const { return rows_; }

 private:
  void flush_block();
  void write_header();

  class Output;  // a file or memory (shard.cpp)
  class FileOutput;
  class MemoryOutput;

  uint32_t block_rows_;
  std::unique_ptr<Output> out_;
  ShardRows pending_;
  std::vector<ShardEpisode> episodes_;
  std::vector<uint64_t> block_offsets_;
  uint64_t rows_ = 0;
  bool closed_ = false;
};

class ShardReader {
 public:
  // Checks magic, version, column layout, header, footer, episode table and
  // block index (blocks themselves are checked when read). Throws InputError.
  explicit ShardReader(std::string path);

  const std::string& path() const { return path_; }
  uint64_t rows() const { return rows_; }
  uint32_t block_rows() const { return block_rows_; }
  size_t blocks() const { return block_offsets_.size(); }
  const std::vector<ShardEpisode>& episodes() const { return episodes_; }
  // One block, CRC and content (token ids < 67, actions < 5, episode indices) checked.
  ShardRows read_block(size_t b) const;
  ShardRows read_all() const;
  // Reads and checks every block.
  void verify() const;

 private:
  std::string path_;
  uint64_t rows_ = 0, file_size_ = 0;
  uint32_t block_rows_ = 0;
  std::vector<ShardEpisode> episodes_;
  std::vector<uint64_t> block_offsets_;
};

}  // namespace mapfw::tokens
