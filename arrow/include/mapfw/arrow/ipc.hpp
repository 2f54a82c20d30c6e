#pragma once
// Arrow IPC *file* format (the `.arrow` files of pyarrow's `ipc.new_file` and
// `ipc.open_file`), written and read from the Arrow columnar specification for
// the column types our datasets use: int8, list<int8> and fixed_size_list<int8>.
//
// File layout: "ARROW1" and 2 bytes of padding; the schema message; one
// message per record batch; the end-of-stream marker; the footer (a
// flatbuffer: version, schema, blocks locating every record batch); the
// footer's size as i32; "ARROW1". A message is 0xFFFFFFFF, the i32 size of
// its flatbuffer metadata (padded so the body starts 8-byte aligned), the
// metadata, then its body: the column buffers in schema order (depth first),
// each padded to a multiple of 8 bytes.
#include <cstdint>
#include <fstream>

#include "mapfw/core/atomic_file.hpp"
#include <span>
#include <string>
#include <vector>

namespace mapfw::arrow {

enum class TypeKind { Int8, List, FixedSizeList, Other };

// A column (or a list's child). Only the types above are written; a file with
// other types opens, and its schema prints, but its batches are not read.
struct Field {
  std::string name;
  TypeKind kind = TypeKind::Int8;
  int32_t list_size = 0;  // FixedSizeList: values per row
  bool nullable = true;
  std::vector<Field> children;  // List and FixedSizeList: the one child
  std::string other;            // TypeKind::Other: the type's name, for messages
  std::string describe() const;  // e.g. "obs: fixed_size_list<item: int8>[256]"
  friend bool operator==(const Field&, const Field&) = default;
};
using Schema = std::vector<Field>;
std::string describe(const Schema& schema);

// Constructors of the fields our datasets use (nullable, as pyarrow's defaults are).
Field int8_field(const std::string& name);
Field list_field(const std::string& name);  // list<item: int8>
Field fixed_list_field(const std::string& name, int32_t size);  // fixed_size_list<item: int8>[size]

// Writes through mapfw::AtomicFile (a temporary file beside `path`, fsync and
// rename on close()); a writer destroyed without close() removes its temporary file.
class FileWriter {
 public:
  FileWriter(std::string path, Schema schema);
  ~FileWriter();
  FileWriter(const FileWriter&) = delete;
  FileWriter& operator=(const FileWriter&) = delete;

  // One record batch of `rows` rows. columns[c] holds the int8 values of
  // column c: `rows` of them for an int8 column, rows * L for a list column
  // whose every row holds L values (L = `list_lengths[c]`, or the fixed size).
  void write_batch(int64_t rows, const std::vector<std::span<const uint8_t>>& columns,
                   const std::vector<int32_t>& list_lengths = {});
  void close();
  uint64_t bytes_written() const { return pos_; }

 private:
  void write(const void* data, size_t n);
  void pad_to_8();
  void write_message(const std::vector<uint8_t>& metadata);
  std::string path_;
  Schema schema_;
  AtomicFile out_;  // temporary file, fsync, rename on close(); removed if never closed
  uint64_t pos_ = 0;
  struct Block {
    int64_t offset;
    int32_t metadata_length;
    int64_t body_length;
  };
  std::vector<Block> blocks_;
  bool closed_ = false;
};

// A record batch as read: per top-level column, its int8 values (for a list
// column the child's values) and, for a list column, its offsets.
struct Column {
  std::span<const uint8_t> values;
  std::vector<int32_t> offsets;  // List only: rows + 1 entries
};
// The columns point into `body`: a Batch moves but is not copied.
struct Batch {
  Batch() = default;
  Batch(Batch&&) = default;
  Batch& operator=(Batch&&) = default;
  Batch(const Batch&) = delete;
  Batch& operator=(const Batch&) = delete;
  int64_t rows = 0;
  std::vector<uint8_t> body;
  std::vector<Column> columns;
};

// Opens a file, checking the magic numbers, the footer and the schema, and
// every record batch's metadata (so the row counts are known). Errors are
// mapfw::InputError naming the file and the part that is wrong.
class FileReader {
 public:
  explicit FileReader(std::string path);
  const std::string& path() const { return path_; }
  const Schema& schema() const { return schema_; }
  size_t batches() const { return blocks_.size(); }
  int64_t batch_rows(size_t i) const { return batch_rows_[i]; }
  int64_t rows() const;
  // Reads and checks batch i (buffer bounds, no nulls, list offsets).
  Batch read_batch(size_t i) const;

 private:
  struct Block {
    int64_t offset;
    int32_t metadata_length;
    int64_t body_length;
  };
  std::vector<uint8_t> read_at(uint64_t offset, uint64_t n, const std::string& what) const;
  std::string path_;
  uint64_t size_ = 0;
  Schema schema_;
  std::vector<Block> blocks_;
  std::vector<int64_t> batch_rows_;
};

}  // namespace mapfw::arrow
