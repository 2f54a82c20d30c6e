// Shard file writer and reader; the byte layout is in docs/shards.md.
#include "mapfw/tokens/shard.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "mapfw/core/byte_io.hpp"
#include "mapfw/core/crc32.hpp"
#include "mapfw/core/errors.hpp"

namespace mapfw::tokens {
namespace {

// Column layout of version 1: name, bytes per element, elements per row.
struct Column {
  const char* name;
  uint8_t elem_bytes;
  uint32_t width;
};
constexpr Column kColumns[] = {{"obs", 1, kSeqLen}, {"next_obs", 1, kSeqLen}, {"action", 1, 1},
                               {"episode", 4, 1},   {"agent", 2, 1},          {"step", 2, 1}};
constexpr size_t kRowBytes = kSeqLen * 2 + 1 + 4 + 2 + 2;
constexpr size_t kFooterBytes = 40;
// An episode record: two u16-length strings, map hash, seed, agents, steps, soc.
constexpr size_t kMinEpisodeBytes = 2 + 2 + 8 + 8 + 4 + 4 + 8;

// A part of the file being built: core's little-endian writer over its bytes.
struct Bytes {
  std::vector<uint8_t> data;
  ByteWriter<std::vector<uint8_t>> w{data};
  Bytes() = default;
  Bytes(const Bytes&) = delete;  // w refers to this object's data
  void str16(const std::string& s) {
    const size_t n = std::min<size_t>(s.size(), 65535);
    w.put<uint16_t>(static_cast<uint16_t>(n));
    w.bytes(s.data(), n);
  }
  void crc() { w.put<uint32_t>(crc32(data)); }
};

// One part of the file read back: core's bounds-checked cursor, whose errors name the
// file and the part (`what`).
class Cursor {
 public:
  Cursor(const std::string& path, const std::vector<uint8_t>& data, const char* what)
      : path_(path), what_(what), r_(data.data(), data.size(), [this](uint64_t, uint64_t) {
          fail("ends early (truncated or corrupt file)");
        }) {}
  Cursor(const Cursor&) = delete;  // the cursor's handler refers to this object
  uint8_t u8() { return r_.get<uint8_t>(); }
  uint16_t u16() { return r_.get<uint16_t>(); }
  uint32_t u32() { return r_.get<uint32_t>(); }
  uint64_t u64() { return r_.get<uint64_t>(); }
  std::string str(size_t n) { return std::string(r_.bytes(n)); }
  std::string str16() { return str(u16()); }
  size_t pos() const { return r_.pos(); }
  // The stored CRC after the bytes read so far must match them.
  void check_crc() {
    const uint32_t computed = crc32(std::span(r_.data(), r_.pos()));
    if (u32() != computed) fail("checksum mismatch (corrupt file)");
  }
  [[noreturn]] void fail(const std::string& msg) const { throw InputError(path_, 0, std::string(what_) + ": " + msg); }

 private:
  const std::string& path_;
  const char* what_;
  ByteReader r_;
};

std::vector<uint8_t> read_range(std::ifstream& in, const std::string& path, uint64_t offset, uint64_t size,
                                const char* what) {
  std::vector<uint8_t> buf(size);
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(size));
  if (!in || static_cast<uint64_t>(in.gcount()) != size)
    throw InputError(path, 0, std::string(what) + ": cannot read " + std::to_string(size) + " bytes at offset " +
                                  std::to_string(offset) + " (truncated file)");
  return buf;
}

std::vector<uint8_t> header_bytes(uint64_t rows, uint32_t block_rows, uint32_t blocks, uint32_t episodes) {
  Bytes h;
  h.w.bytes(kShardMagic, 8);
  h.w.put<uint32_t>(kShardVersion);
  h.w.put<uint32_t>(0);  // header size, patched below
  h.w.put<uint64_t>(rows);
  h.w.put<uint32_t>(block_rows);
  h.w.put<uint32_t>(blocks);
  h.w.put<uint32_t>(episodes);
  h.w.put<uint32_t>(static_cast<uint32_t>(std::size(kColumns)));
  for (const Column& c : kColumns) {
    h.w.put<uint8_t>(static_cast<uint8_t>(std::strlen(c.name)));
    h.w.bytes(c.name, std::strlen(c.name));
    h.w.put<uint8_t>(c.elem_bytes);
    h.w.put<uint32_t>(c.width);
  }
  h.w.patch<uint32_t>(12, static_cast<uint32_t>(h.data.size() + 4));
  h.crc();
  return std::move(h.data);
}

}  // namespace

// ---- rows -------------------------------------------------------------------

void ShardRows::clear() {
  obs.clear(), next_obs.clear(), action.clear(), episode.clear(), agent.clear(), step.clear();
}

void ShardRows::reserve(size_t rows) {
  obs.reserve(rows * kSeqLen), next_obs.reserve(rows * kSeqLen), action.reserve(rows);
  episode.reserve(rows), agent.reserve(rows), step.reserve(rows);
}

void ShardRows::add(std::span<const uint8_t> o, std::span<const uint8_t> next, uint8_t a, uint32_t episode_index,
                    uint16_t agent_index, uint16_t t) {
  if (o.size() != static_cast<size_t>(kSeqLen) || next.size() != static_cast<size_t>(kSeqLen))
    throw std::invalid_argument("shard row: observations must hold 256 tokens");
  obs.insert(obs.end(), o.begin(), o.end());
  next_obs.insert(next_obs.end(), next.begin(), next.end());
  action.push_back(a);
  episode.push_back(episode_index);
  agent.push_back(agent_index);
  step.push_back(t);
}

void ShardRows::append(const ShardRows& other, uint32_t episode_offset) {
  obs.insert(obs.end(), other.obs.begin(), other.obs.end());
  next_obs.insert(next_obs.end(), other.next_obs.begin(), other.next_obs.end());
  action.insert(action.end(), other.action.begin(), other.action.end());
  for (uint32_t e : other.episode) episode.push_back(e + episode_offset);
  agent.insert(agent.end(), other.agent.begin(), other.agent.end());
  step.insert(step.end(), other.step.begin(), other.step.end());
}

// ---- writer -----------------------------------------------------------------

// Where the bytes go. The header is written first and rewritten at close (its counts), so an
// output can overwrite what it holds; commit() makes it complete.
class ShardWriter::Output {
 public:
  virtual ~Output() = default;
  virtual void write(const void* data, size_t bytes) = 0;
  virtual void write_at(uint64_t offset, const void* data, size_t bytes) = 0;
  virtual uint64_t size() const = 0;
  virtual void commit() = 0;
};

class ShardWriter::FileOutput final : public ShardWriter::Output {
 public:
  explicit FileOutput(const std::string& path) : file_(path) {}
  void write(const void* data, size_t bytes) override { file_.write(data, bytes); }
  void write_at(uint64_t offset, const void* data, size_t bytes) override { file_.write_at(offset, data, bytes); }
  uint64_t size() const override { return file_.size(); }
  void commit() override { file_.commit(); }

 private:
  AtomicFile file_;
};

class ShardWriter::MemoryOutput final : public ShardWriter::Output {
 public:
  explicit MemoryOutput(std::string* bytes) : bytes_(bytes) { bytes_->clear(); }
  void write(const void* data, size_t bytes) override { bytes_->append(static_cast<const char*>(data), bytes); }
  void write_at(uint64_t offset, const void* data, size_t bytes) override {
    std::memcpy(bytes_->data() + offset, data, bytes);
  }
  uint64_t size() const override { return bytes_->size(); }
  void commit() override {}

 private:
  std::string* bytes_;
};

ShardWriter::ShardWriter(std::string path, uint32_t block_rows)
    : block_rows_(std::max<uint32_t>(block_rows, 1)), out_(std::make_unique<FileOutput>(path)) {
  write_header();  // placeholder counts, rewritten by close()
  pending_.reserve(block_rows_);
}

ShardWriter::ShardWriter(std::string* bytes, uint32_t block_rows)
    : block_rows_(std::max<uint32_t>(block_rows, 1)), out_(std::make_unique<MemoryOutput>(bytes)) {
  write_header();
  pending_.reserve(block_rows_);
}

ShardWriter::~ShardWriter() = default;

void ShardWriter::write_header() {
  const std::vector<uint8_t> h = header_bytes(rows_, block_rows_, static_cast<uint32_t>(block_offsets_.size()),
                                              static_cast<uint32_t>(episodes_.size()));
  if (out_->size() == 0) out_->write(h.data(), h.size());
  else out_->write_at(0, h.data(), h.size());  // same size: only the counts differ
}

uint32_t ShardWriter::add_episode(const ShardEpisode& e) {
  episodes_.push_back(e);
  return static_cast<uint32_t>(episodes_.size() - 1);
}

void ShardWriter::add_row(std::span<const uint8_t> obs, std::span<const uint8_t> next, uint8_t action,
                          uint32_t episode, uint16_t agent, uint16_t step) {
  if (episode >= episodes_.size())
    throw std::invalid_argument("shard row refers to episode " + std::to_string(episode) + " before it was added");
  pending_.add(obs, next, action, episode, agent, step);
  ++rows_;
  if (pending_.size() >= block_rows_) flush_block();
}

void ShardWriter::add_rows(const ShardRows& rows) {
  for (size_t r = 0; r < rows.size(); ++r)
    add_row(rows.obs_row(r), rows.next_row(r), rows.action[r], rows.episode[r], rows.agent[r], rows.step[r]);
}

void ShardWriter::flush_block() {
  if (pending_.size() == 0) return;
  const uint32_t n = static_cast<uint32_t>(pending_.size());
  Bytes b;
  b.data.reserve(8 + n * kRowBytes);
  b.w.put<uint32_t>(n);
  b.w.bytes(pending_.obs.data(), pending_.obs.size());
  b.w.bytes(pending_.next_obs.data(), pending_.next_obs.size());
  b.w.bytes(pending_.action.data(), pending_.action.size());
  for (uint32_t e : pending_.episode) b.w.put<uint32_t>(e);
  for (uint16_t a : pending_.agent) b.w.put<uint16_t>(a);
  for (uint16_t s : pending_.step) b.w.put<uint16_t>(s);
  b.crc();
  block_offsets_.push_back(out_->size());
  out_->write(b.data.data(), b.data.size());
  pending_.clear();
}

void ShardWriter::close() {
  if (closed_) return;
  flush_block();
  const uint64_t episodes_offset = out_->size();
  Bytes e;
  e.w.put<uint32_t>(static_cast<uint32_t>(episodes_.size()));
  for (const ShardEpisode& ep : episodes_) {
    e.str16(ep.instance);
    e.str16(ep.map_name);
    e.w.put<uint64_t>(ep.map_hash);
    e.w.put<uint64_t>(ep.seed);
    e.w.put<uint32_t>(ep.agents);
    e.w.put<uint32_t>(ep.steps);
    e.w.put<uint64_t>(static_cast<uint64_t>(ep.soc));
  }
  e.crc();
  out_->write(e.data.data(), e.data.size());
  const uint64_t index_offset = out_->size();
  Bytes idx;
  for (uint64_t off : block_offsets_) idx.w.put<uint64_t>(off);
  idx.crc();
  out_->write(idx.data.data(), idx.data.size());
  Bytes f;
  f.w.put<uint64_t>(episodes_offset);
  f.w.put<uint64_t>(index_offset);
  f.w.put<uint64_t>(rows_);
  f.w.put<uint32_t>(static_cast<uint32_t>(block_offsets_.size()));
  f.crc();
  f.w.bytes(kShardEndMagic, 8);
  out_->write(f.data.data(), f.data.size());
  write_header();
  out_->commit();
  closed_ = true;
}

// ---- reader -----------------------------------------------------------------

ShardReader::ShardReader(std::string path) : path_(std::move(path)) {
  std::ifstream in(path_, std::ios::binary);
  if (!in) throw InputError(path_, 0, "cannot open shard file");
  in.seekg(0, std::ios::end);
  file_size_ = static_cast<uint64_t>(in.tellg());
  if (file_size_ < 40) throw InputError(path_, 0, "file of " + std::to_string(file_size_) + " bytes is too short for a shard (truncated)");

  // Header.
  std::vector<uint8_t> head = read_range(in, path_, 0, 16, "header");
  if (std::memcmp(head.data(), kShardMagic, 8) != 0) throw InputError(path_, 0, "not a mapfw shard (bad magic)");
  Cursor h0(path_, head, "header");
  h0.str(8);
  const uint32_t version = h0.u32();
  if (version != kShardVersion)
    throw InputError(path_, 0, "shard version " + std::to_string(version) + " is not supported (this build reads " +
                                   std::to_string(kShardVersion) + ")");
  const uint32_t header_size = h0.u32();
  if (header_size < 44 || header_size > 4096 || header_size + kFooterBytes > file_size_)
    throw InputError(path_, 0, "header size " + std::to_string(header_size) + " is impossible (corrupt or truncated)");
  head = read_range(in, path_, 0, header_size, "header");
  Cursor h(path_, head, "header");
  h.str(16);
  rows_ = h.u64();
  block_rows_ = h.u32();
  const uint32_t blocks = h.u32();
  const uint32_t episodes = h.u32();
  const uint32_t columns = h.u32();
  if (columns != std::size(kColumns)) h.fail("column layout has " + std::to_string(columns) + " columns, expected 6");
  for (const Column& c : kColumns) {
    const std::string name = h.str(h.u8());
    const uint8_t bytes = h.u8();
    const uint32_t width = h.u32();
    if (name != c.name || bytes != c.elem_bytes || width != c.width)
      h.fail("column '" + name + "' does not match the version-1 layout (expected '" + c.name + "')");
  }
  h.check_crc();

  // Footer: its end marker is the last thing close() writes, so its absence means truncation.
  std::vector<uint8_t> foot = read_range(in, path_, file_size_ - kFooterBytes, kFooterBytes, "footer");
  if (std::memcmp(foot.data() + kFooterBytes - 8, kShardEndMagic, 8) != 0)
    throw InputError(path_, 0, "no end marker: the shard is truncated or was not closed");
  Cursor f(path_, foot, "footer");
  const uint64_t episodes_offset = f.u64(), index_offset = f.u64(), footer_rows = f.u64();
  const uint32_t footer_blocks = f.u32();
  f.check_crc();
  if (footer_rows != rows_ || footer_blocks != blocks)
    f.fail("row or block count differs from the header (corrupt file)");
  // The offsets come from the file: compared without sums that could wrap around 2^64.
  const uint64_t index_bytes = blocks * 8ull + 4;  // at most 2^35: no wrap
  if (episodes_offset < header_size || index_offset < episodes_offset || index_offset > file_size_ ||
      file_size_ - index_offset != index_bytes + kFooterBytes)
    f.fail("section offsets do not fit the file size (truncated or corrupt file)");

  // Episode table.
  const std::vector<uint8_t> ep_bytes = read_range(in, path_, episodes_offset, index_offset - episodes_offset, "episode table");
  Cursor e(path_, ep_bytes, "episode table");
  const uint32_t count = e.u32();
  if (count != episodes) e.fail("holds " + std::to_string(count) + " episodes, header says " + std::to_string(episodes));
  // Each record takes at least kMinEpisodeBytes (empty names): a count the table's bytes cannot
  // hold is refused before anything is sized from it.
  if (ep_bytes.size() < 8 || count > (ep_bytes.size() - 8) / kMinEpisodeBytes)
    e.fail(std::to_string(count) + " episodes cannot fit in " + std::to_string(ep_bytes.size()) +
           " bytes (corrupt file)");
  episodes_.resize(count);
  for (ShardEpisode& ep : episodes_) {
    ep.instance = e.str16();
    ep.map_name = e.str16();
    ep.map_hash = e.u64();
    ep.seed = e.u64();
    ep.agents = e.u32();
    ep.steps = e.u32();
    ep.soc = static_cast<int64_t>(e.u64());
  }
  e.check_crc();
  if (e.pos() != ep_bytes.size()) e.fail("has trailing bytes (corrupt file)");

  // Block index: blocks are contiguous from the header to the episode table and
  // their sizes must add up to the row count.
  const std::vector<uint8_t> idx_bytes = read_range(in, path_, index_offset, blocks * 8ull + 4, "block index");
  Cursor ix(path_, idx_bytes, "block index");
  block_offsets_.resize(blocks);
  for (uint64_t& off : block_offsets_) off = ix.u64();
  ix.check_crc();
  uint64_t expected = header_size, implied_rows = 0;
  for (uint32_t b = 0; b < blocks; ++b) {
    if (block_offsets_[b] != expected) ix.fail("block " + std::to_string(b) + " is not where it should be (corrupt file)");
    const uint64_t end = b + 1 < blocks ? block_offsets_[b + 1] : episodes_offset;
    if (end <= expected + 8 || (end - expected - 8) % kRowBytes != 0)
      ix.fail("block " + std::to_string(b) + " has an impossible size (corrupt file)");
    implied_rows += (end - expected - 8) / kRowBytes;
    expected = end;
  }
  if (expected != episodes_offset)
    ix.fail("blocks do not end at the episode table (corrupt file)");
  if (implied_rows != rows_) ix.fail("blocks hold " + std::to_string(implied_rows) + " rows, header says " + std::to_string(rows_));
}

ShardRows ShardReader::read_block(size_t b) const {
  if (b >= block_offsets_.size()) throw std::out_of_range("shard block " + std::to_string(b) + " does not exist");
  std::ifstream in(path_, std::ios::binary);
  if (!in) throw InputError(path_, 0, "cannot open shard file");
  const uint64_t begin = block_offsets_[b];
  uint64_t end;
  if (b + 1 < block_offsets_.size()) {
    end = block_offsets_[b + 1];
  } else {
    // The episode table follows the last block; its offset is in the footer.
    const std::vector<uint8_t> foot = read_range(in, path_, file_size_ - kFooterBytes, 8, "footer");
    end = load_le<uint64_t>(foot.data());
  }
  // The constructor checked these offsets; a file replaced or grown since then must not size a buffer.
  if (end < begin || end > file_size_)
    throw InputError(path_, 0, "block " + std::to_string(b) + ": offsets changed since the shard was opened");
  const std::vector<uint8_t> data = read_range(in, path_, begin, end - begin, "block");
  const std::string what = "block " + std::to_string(b);
  Cursor c(path_, data, what.c_str());
  const uint32_t n = c.u32();
  if (8ull + n * kRowBytes != data.size()) c.fail("row count does not match its size (corrupt file)");
  const uint32_t stored = load_le<uint32_t>(data.data() + data.size() - 4);
  if (crc32(std::span(data).first(data.size() - 4)) != stored) c.fail("checksum mismatch (corrupt file)");
  ShardRows rows;
  const uint8_t* p = data.data() + 4;
  rows.obs.assign(p, p + n * kSeqLen), p += n * kSeqLen;
  rows.next_obs.assign(p, p + n * kSeqLen), p += n * kSeqLen;
  rows.action.assign(p, p + n), p += n;
  rows.episode.resize(n), rows.agent.resize(n), rows.step.resize(n);
  for (uint32_t r = 0; r < n; ++r, p += 4) rows.episode[r] = load_le<uint32_t>(p);
  for (uint32_t r = 0; r < n; ++r, p += 2) rows.agent[r] = load_le<uint16_t>(p);
  for (uint32_t r = 0; r < n; ++r, p += 2) rows.step[r] = load_le<uint16_t>(p);
  // A CRC-valid block can still hold values no writer produces (a buggy writer): say where.
  for (size_t i = 0; i < rows.obs.size(); ++i)
    if (rows.obs[i] >= kVocabSize || rows.next_obs[i] >= kVocabSize)
      c.fail("row " + std::to_string(i / kSeqLen) + " holds a token outside the 67-token vocabulary");
  for (uint32_t r = 0; r < n; ++r) {
    if (rows.action[r] >= 5) c.fail("row " + std::to_string(r) + " holds action " + std::to_string(rows.action[r]));
    if (rows.episode[r] >= episodes_.size()) c.fail("row " + std::to_string(r) + " refers to a missing episode");
  }
  return rows;
}

ShardRows ShardReader::read_all() const {
  ShardRows all;
  all.reserve(rows_);
  for (size_t b = 0; b < blocks(); ++b) all.append(read_block(b));
  return all;
}

void ShardReader::verify() const {
  for (size_t b = 0; b < blocks(); ++b) read_block(b);
}

}  // namespace mapfw::tokens
