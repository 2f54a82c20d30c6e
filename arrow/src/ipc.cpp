// Arrow IPC file writer and reader; see ipc.hpp for the layout.
#include "mapfw/arrow/ipc.hpp"

#include <cstring>
#include <filesystem>

#include <algorithm>

#include "mapfw/arrow/flatbuffer.hpp"
#include "mapfw/core/byte_io.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/foreign_text.hpp"

namespace mapfw::arrow {

namespace {

using fb::Builder;

// Values from the Arrow flatbuffer schemas (format/Schema.fbs, Message.fbs, File.fbs).
constexpr int16_t kMetadataV5 = 4;
constexpr uint8_t kTypeInt = 2, kTypeList = 12, kTypeFixedSizeList = 16;  // union Type
constexpr uint8_t kHeaderSchema = 1, kHeaderRecordBatch = 3;              // union MessageHeader
// Field slots (a union takes two: its type tag, then the value).
enum FieldSlot : uint16_t { kFieldName = 0, kFieldNullable = 1, kFieldTypeType = 2, kFieldType = 3, kFieldDictionary = 4,
                            kFieldChildren = 5 };
enum SchemaSlot : uint16_t { kSchemaEndianness = 0, kSchemaFields = 1 };
enum MessageSlot : uint16_t { kMessageVersion = 0, kMessageHeaderType = 1, kMessageHeader = 2, kMessageBodyLength = 3 };
enum BatchSlot : uint16_t { kBatchLength = 0, kBatchNodes = 1, kBatchBuffers = 2, kBatchCompression = 3 };
enum FooterSlot : uint16_t { kFooterVersion = 0, kFooterSchema = 1, kFooterDictionaries = 2, kFooterRecordBatches = 3 };
constexpr char kMagic[6] = {'A', 'R', 'R', 'O', 'W', '1'};
constexpr uint32_t kContinuation = 0xFFFFFFFFu;
constexpr int kMaxDepth = 32;      // nested types deeper than this are refused (hostile files)
constexpr int kMaxFields = 4096;   // as are schemas of more fields, counting children: offsets in a
                                   // hostile footer can share child tables, so a small file could
                                   // otherwise describe an exponentially large tree
// A record batch's metadata is its field nodes and buffers (16 bytes each, at most three
// buffers and two nodes per field) and a few tables: more than this is not a record batch.
constexpr uint64_t kBatchMetadataBase = 4096, kBatchMetadataPerField = 128;
constexpr size_t kMaxDescribed = 240;  // bytes of a schema description in a message

uint64_t pad8(uint64_t n) { return (n + 7) / 8 * 8; }

Builder::Writer field_writer(const Field& f) {
  return [&f](Builder& b) {
    std::vector<Builder::Field> fields{
        Builder::offset(kFieldName, [&f](Builder& c) { return c.string(f.name); }),
        Builder::u8(kFieldNullable, f.nullable ? 1 : 0),
    };
    switch (f.kind) {
      case TypeKind::Int8:
        fields.push_back(Builder::u8(kFieldTypeType, kTypeInt));
        fields.push_back(Builder::offset(kFieldType, [](Builder& c) {
          return c.table({Builder::i32(0, 8), Builder::u8(1, 1)});  // Int{bitWidth 8, is_signed}
        }));
        break;
      case TypeKind::List:
        fields.push_back(Builder::u8(kFieldTypeType, kTypeList));
        fields.push_back(Builder::offset(kFieldType, [](Builder& c) { return c.table({}); }));
        break;
      case TypeKind::FixedSizeList:
        fields.push_back(Builder::u8(kFieldTypeType, kTypeFixedSizeList));
        fields.push_back(Builder::offset(kFieldType, [&f](Builder& c) { return c.table({Builder::i32(0, f.list_size)}); }));
        break;
      case TypeKind::Other:
        throw std::invalid_argument("arrow writer: column " + f.name + " has a type this writer does not write");
    }
    // Readers (Arrow C++ among them) require the children vector, empty or not.
    fields.push_back(Builder::offset(kFieldChildren, [&f](Builder& c) {
      std::vector<Builder::Writer> kids;
      for (const auto& child : f.children) kids.push_back(field_writer(child));
      return c.tables(kids);
    }));
    return b.table(fields);
  };
}

Builder::Writer schema_writer(const Schema& schema) {
  return [&schema](Builder& b) {
    return b.table({Builder::i16(kSchemaEndianness, 0),  // little-endian
                    Builder::offset(kSchemaFields, [&schema](Builder& c) {
                      std::vector<Builder::Writer> fields;
                      for (const auto& f : schema) fields.push_back(field_writer(f));
                      return c.tables(fields);
                    })});
  };
}

// ---- reading helpers ---------------------------------------------------------

// `name_bytes`: what the names may still take. Each name's bytes lie in the footer, so
// together they cannot exceed it, unless a hostile footer points many fields at one long
// string (4,096 fields on one 200 KB name: 820 MB of names from a 221 KB file).
Field read_field(const fb::Table& t, int depth, int& budget, uint64_t& name_bytes) {
  const fb::Buffer& buf = t.buffer();
  if (depth > kMaxDepth) buf.fail("schema nested deeper than " + std::to_string(kMaxDepth) + " levels");
  if (--budget < 0) buf.fail("schema of more than " + std::to_string(kMaxFields) + " fields");
  Field f;
  f.name = t.string(kFieldName).value_or("");
  if (f.name.size() > name_bytes)
    buf.fail("field names of more bytes than the " + std::to_string(buf.bytes.size()) +
             "-byte footer holds (fields share one name: corrupt or hostile)");
  name_bytes -= f.name.size();
  f.nullable = t.u8(kFieldNullable) != 0;
  const uint8_t type = t.u8(kFieldTypeType);
  const auto type_table = t.table(kFieldType);
  if (t.has(kFieldDictionary)) {
    f.kind = TypeKind::Other;
    f.other = "dictionary-encoded";
  } else if (type == kTypeInt && type_table) {
    const int32_t bits = type_table->i32(0);
    const bool is_signed = type_table->u8(1) != 0;
    if (bits == 8 && is_signed) {
      f.kind = TypeKind::Int8;
    } else {
      f.kind = TypeKind::Other;
      f.other = std::string(is_signed ? "int" : "uint") + std::to_string(bits);
    }
  } else if (type == kTypeList) {
    f.kind = TypeKind::List;
  } else if (type == kTypeFixedSizeList && type_table) {
    f.kind = TypeKind::FixedSizeList;
    f.list_size = type_table->i32(0);
    if (f.list_size < 0) buf.fail("fixed_size_list of negative size");
  } else {
    f.kind = TypeKind::Other;
    f.other = "type #" + std::to_string(type);
  }
  const fb::Vector kids = t.vector(kFieldChildren);
  for (uint32_t i = 0; i < kids.size(); ++i)
    f.children.push_back(read_field(kids.table(i), depth + 1, budget, name_bytes));
  if ((f.kind == TypeKind::List || f.kind == TypeKind::FixedSizeList) && f.children.size() != 1)
    buf.fail("list column " + foreign_text(f.name) + " has " + std::to_string(f.children.size()) + " children, not 1");
  return f;
}

std::string type_name(const Field& f) {
  switch (f.kind) {
    case TypeKind::Int8:
      return "int8";
    case TypeKind::List:
      return "list<" + f.children.at(0).describe() + ">";
    case TypeKind::FixedSizeList:
      return "fixed_size_list<" + f.children.at(0).describe() + ">[" + std::to_string(f.list_size) + "]";
    case TypeKind::Other:
      break;
  }
  return f.other;
}

}  // namespace

std::string Field::describe() const { return shown_name(name) + ": " + type_name(*this) + (nullable ? "" : " not null"); }

std::string describe(const Schema& schema) {
  std::string s;
  for (size_t i = 0; i < schema.size(); ++i) {
    if (s.size() > kMaxDescribed) {
      s += ", ... (" + std::to_string(schema.size()) + " fields)";
      break;
    }
    s += (s.empty() ? "" : ", ") + schema[i].describe();
  }
  return s;
}

Field int8_field(const std::string& name) { return Field{name, TypeKind::Int8, 0, true, {}, {}}; }
Field list_field(const std::string& name) { return Field{name, TypeKind::List, 0, true, {int8_field("item")}, {}}; }
Field fixed_list_field(const std::string& name, int32_t size) {
  return Field{name, TypeKind::FixedSizeList, size, true, {int8_field("item")}, {}};
}

// ---- FileWriter --------------------------------------------------------------

FileWriter::FileWriter(std::string path, Schema schema)
    : path_(std::move(path)), schema_(std::move(schema)), out_(path_) {
  for (const auto& f : schema_) {
    const bool flat = f.kind == TypeKind::Int8;
    const bool list = (f.kind == TypeKind::List || f.kind == TypeKind::FixedSizeList) && f.children.size() == 1 &&
                      f.children[0].kind == TypeKind::Int8;
    if (!flat && !list) throw std::invalid_argument("arrow writer: column " + f.describe() + " is not written");
  }
  write(kMagic, 6);
  pad_to_8();
  Builder::Writer header = schema_writer(schema_);
  write_message(Builder::finish([&header](Builder& b) {
    return b.table({Builder::i16(kMessageVersion, kMetadataV5), Builder::u8(kMessageHeaderType, kHeaderSchema),
                    Builder::offset(kMessageHeader, header), Builder::i64(kMessageBodyLength, 0)});
  }));
}

FileWriter::~FileWriter() = default;  // an unclosed file's temporary is removed by AtomicFile

void FileWriter::write(const void* data, size_t n) {
  out_.write(data, n);
  pos_ += n;
}

void FileWriter::pad_to_8() {
  static const char zeros[8] = {};
  write(zeros, pad8(pos_) - pos_);
}

void FileWriter::write_message(const std::vector<uint8_t>& metadata) {
  // metadata is a multiple of 8 bytes long (Builder::finish pads it), so the
  // body that follows the 8-byte prefix and the metadata starts aligned.
  const uint32_t cont = kContinuation;
  const auto size = static_cast<int32_t>(metadata.size());
  uint8_t prefix[8];
  store_le(prefix, cont);
  store_le(prefix + 4, size);
  write(prefix, 8);
  write(metadata.data(), metadata.size());
}

void FileWriter::write_batch(int64_t rows, const std::vector<std::span<const uint8_t>>& columns,
                             const std::vector<int32_t>& list_lengths) {
  if (columns.size() != schema_.size()) throw std::invalid_argument("arrow writer: wrong number of columns");
  // The buffers of every column, in schema order: (offset in the body, length).
  std::vector<uint8_t> nodes, buffers;
  uint64_t body = 0;
  auto add_buffer = [&](uint64_t length) {
    ByteWriter w(buffers);
    w.put<uint64_t>(body);
    w.put<uint64_t>(length);
    body += pad8(length);
  };
  auto add_node = [&](int64_t length) {
    ByteWriter w(nodes);
    w.put<uint64_t>(static_cast<uint64_t>(length));
    w.put<uint64_t>(0);  // null_count: our columns have no nulls
  };
  std::vector<int32_t> lengths(schema_.size(), 0);
  for (size_t c = 0; c < schema_.size(); ++c) {
    const Field& f = schema_[c];
    add_node(rows);
    add_buffer(0);  // validity bitmap: omitted, as null_count is 0
    if (f.kind == TypeKind::Int8) {
      if (static_cast<int64_t>(columns[c].size()) != rows) throw std::invalid_argument("arrow writer: int8 column size");
      add_buffer(static_cast<uint64_t>(rows));
      continue;
    }
    lengths[c] = f.kind == TypeKind::FixedSizeList ? f.list_size : (c < list_lengths.size() ? list_lengths[c] : 0);
    const int64_t values = rows * lengths[c];
    if (static_cast<int64_t>(columns[c].size()) != values) throw std::invalid_argument("arrow writer: list column size");
    if (f.kind == TypeKind::List) add_buffer(static_cast<uint64_t>(rows + 1) * 4);  // int32 offsets
    add_node(values);
    add_buffer(0);
    add_buffer(static_cast<uint64_t>(values));
  }
  const uint64_t offset = pos_;
  const std::vector<uint8_t> metadata = Builder::finish([&](Builder& b) {
    const Builder::Writer batch = [&](Builder& c) {
      return c.table({Builder::i64(kBatchLength, rows),
                      Builder::offset(kBatchNodes, [&](Builder& d) { return d.structs(nodes.data(), 16, nodes.size() / 16, 8); }),
                      Builder::offset(kBatchBuffers,
                                      [&](Builder& d) { return d.structs(buffers.data(), 16, buffers.size() / 16, 8); })});
    };
    return b.table({Builder::i16(kMessageVersion, kMetadataV5), Builder::u8(kMessageHeaderType, kHeaderRecordBatch),
                    Builder::offset(kMessageHeader, batch), Builder::i64(kMessageBodyLength, static_cast<int64_t>(body))});
  });
  write_message(metadata);
  const uint64_t body_start = pos_;
  std::vector<uint8_t> offsets;
  for (size_t c = 0; c < schema_.size(); ++c) {
    if (schema_[c].kind == TypeKind::List) {
      // Every row holds lengths[c] values: offsets 0, L, 2L, ..., written in chunks.
      constexpr int64_t kChunk = 1 << 14;
      for (int64_t first = 0; first <= rows; first += kChunk) {
        offsets.clear();
        for (int64_t i = first; i <= rows && i < first + kChunk; ++i)
          ByteWriter(offsets).put<uint32_t>(static_cast<uint32_t>(i * lengths[c]));
        write(offsets.data(), offsets.size());
      }
      pad_to_8();
    }
    write(columns[c].data(), columns[c].size());
    pad_to_8();
  }
  if (pos_ - body_start != body) throw std::logic_error("arrow writer: body size mismatch");
  blocks_.push_back({static_cast<int64_t>(offset), static_cast<int32_t>(body_start - offset), static_cast<int64_t>(body)});
}

void FileWriter::close() {
  if (closed_) return;
  uint8_t eos[8];  // end-of-stream marker
  store_le(eos, kContinuation);
  store_le(eos + 4, uint32_t{0});
  write(eos, 8);
  std::vector<uint8_t> blocks;
  for (const Block& blk : blocks_) {
    ByteWriter w(blocks);
    w.put<uint64_t>(static_cast<uint64_t>(blk.offset));
    w.put<uint32_t>(static_cast<uint32_t>(blk.metadata_length));
    w.put<uint32_t>(0);  // struct padding
    w.put<uint64_t>(static_cast<uint64_t>(blk.body_length));
  }
  Builder::Writer schema = schema_writer(schema_);
  const std::vector<uint8_t> footer = Builder::finish([&](Builder& b) {
    return b.table({Builder::i16(kFooterVersion, kMetadataV5), Builder::offset(kFooterSchema, schema),
                    Builder::offset(kFooterDictionaries, [](Builder& c) { return c.structs(nullptr, 24, 0, 8); }),
                    Builder::offset(kFooterRecordBatches,
                                    [&](Builder& c) { return c.structs(blocks.data(), 24, blocks_.size(), 8); })});
  });
  write(footer.data(), footer.size());
  uint8_t size[4];
  store_le(size, static_cast<uint32_t>(footer.size()));
  write(size, 4);
  write(kMagic, 6);
  out_.commit();
  closed_ = true;
}

// ---- FileReader --------------------------------------------------------------

std::vector<uint8_t> FileReader::read_at(uint64_t offset, uint64_t n, const std::string& what) const {
  if (offset > size_ || n > size_ - offset) {
    throw InputError(path_, 0, what + ": bytes " + std::to_string(offset) + ".." + std::to_string(offset + n) +
                                   " lie outside the " + std::to_string(size_) + "-byte file (truncated or corrupt)");
  }
  std::ifstream in(path_, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(offset));
  std::vector<uint8_t> out(n);
  in.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(n));
  if (!in) throw InputError(path_, 0, what + ": read failed");
  return out;
}

FileReader::FileReader(std::string path) : path_(std::move(path)) {
  std::error_code ec;
  size_ = std::filesystem::file_size(path_, ec);
  if (ec) throw InputError(path_, 0, "cannot open: " + ec.message());
  if (size_ < 8 + 10) throw InputError(path_, 0, "too short for an Arrow IPC file (" + std::to_string(size_) + " bytes)");
  const auto head = read_at(0, 6, "file header");
  if (std::memcmp(head.data(), kMagic, 6) != 0) {
    throw InputError(path_, 0, "not an Arrow IPC file (no ARROW1 magic at the start; an Arrow *stream* file is not supported)");
  }
  const auto tail = read_at(size_ - 10, 10, "file trailer");
  if (std::memcmp(tail.data() + 4, kMagic, 6) != 0)
    throw InputError(path_, 0, "no ARROW1 magic at the end: the file is truncated or was not closed");
  const auto footer_size = load_le<uint32_t>(tail.data());
  if (footer_size == 0 || footer_size > size_ - 18)
    throw InputError(path_, 0, "footer size " + std::to_string(footer_size) + " does not fit the file (corrupt)");
  const uint64_t footer_at = size_ - 10 - footer_size;
  const std::vector<uint8_t> footer_bytes = read_at(footer_at, footer_size, "footer");
  const fb::Buffer fbuf{footer_bytes, path_, "footer"};
  const fb::Table root = fb::Table::root(fbuf);
  const auto schema = root.table(kFooterSchema);
  if (!schema) fbuf.fail("no schema");
  if (schema->i16(kSchemaEndianness) != 0) fbuf.fail("big-endian data is not supported");
  const fb::Vector fields = schema->vector(kSchemaFields);
  int budget = kMaxFields;
  uint64_t name_bytes = footer_bytes.size();
  for (uint32_t i = 0; i < fields.size(); ++i) schema_.push_back(read_field(fields.table(i), 0, budget, name_bytes));
  const uint64_t max_metadata = kBatchMetadataBase + kBatchMetadataPerField * static_cast<uint64_t>(kMaxFields - budget);
  if (root.vector(kFooterDictionaries).size() > 0) fbuf.fail("dictionary batches are not supported");
  const fb::Vector blocks = root.vector(kFooterRecordBatches);
  for (uint32_t i = 0; i < blocks.size(); ++i) {
    const size_t at = blocks.struct_at(i, 24);
    const uint8_t* p = footer_bytes.data() + at;
    Block b{static_cast<int64_t>(load_le<uint64_t>(p)), static_cast<int32_t>(load_le<uint32_t>(p + 8)), static_cast<int64_t>(load_le<uint64_t>(p + 16))};
    const std::string what = "record batch " + std::to_string(i);
    if (b.offset < 8 || b.metadata_length < 8 || b.body_length < 0 ||
        static_cast<uint64_t>(b.offset) + static_cast<uint64_t>(b.metadata_length) + static_cast<uint64_t>(b.body_length) >
            footer_at) {
      throw InputError(path_, 0, what + ": its block lies outside the data part of the file (corrupt footer)");
    }
    if (static_cast<uint64_t>(b.metadata_length) > max_metadata)
      throw InputError(path_, 0, what + ": " + std::to_string(b.metadata_length) + " bytes of metadata, more than the " +
                                     std::to_string(max_metadata) + " a batch of this schema needs (corrupt footer)");
    blocks_.push_back(b);
  }
  // Every batch has bytes of its own: a footer that names one batch twice (or two that
  // overlap) would make its rows count, and train, twice (2,000 entries naming one batch
  // once made 412 rows read as 824,000).
  std::vector<size_t> order(blocks_.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return blocks_[a].offset < blocks_[b].offset; });
  for (size_t k = 1; k < order.size(); ++k) {
    const Block &before = blocks_[order[k - 1]], &after = blocks_[order[k]];
    const uint64_t end = static_cast<uint64_t>(before.offset) + static_cast<uint64_t>(before.metadata_length) +
                         static_cast<uint64_t>(before.body_length);
    if (static_cast<uint64_t>(after.offset) < end)
      throw InputError(path_, 0, "record batches " + std::to_string(std::min(order[k - 1], order[k])) + " and " +
                                     std::to_string(std::max(order[k - 1], order[k])) +
                                     (after.offset == before.offset ? " are the same bytes" : " overlap") +
                                     " (offset " + std::to_string(after.offset) + "): the footer is corrupt");
  }
  // Each batch's metadata, for its row count (a few hundred bytes per batch).
  for (size_t i = 0; i < blocks_.size(); ++i) {
    const auto meta = read_at(static_cast<uint64_t>(blocks_[i].offset), static_cast<uint64_t>(blocks_[i].metadata_length),
                              "record batch " + std::to_string(i));
    size_t skip = load_le<uint32_t>(meta.data()) == kContinuation ? 8 : 4;  // files before Arrow 0.15 have no continuation marker
    const fb::Buffer mbuf{std::span<const uint8_t>(meta).subspan(skip), path_, "record batch " + std::to_string(i)};
    const fb::Table msg = fb::Table::root(mbuf);
    if (msg.u8(kMessageHeaderType) != kHeaderRecordBatch) mbuf.fail("message is not a record batch");
    const auto rb = msg.table(kMessageHeader);
    if (!rb) mbuf.fail("record batch message without a header");
    const int64_t rows = rb->i64(kBatchLength);
    if (rows < 0) mbuf.fail("negative row count");
    // Every column read takes at least a byte a row, so a body holds at most as many rows as
    // it has bytes; the batches' bytes are disjoint, so their rows add up within the file.
    if (!schema_.empty() && rows > blocks_[i].body_length)
      mbuf.fail(std::to_string(rows) + " rows in a body of " + std::to_string(blocks_[i].body_length) + " bytes");
    batch_rows_.push_back(rows);
  }
}

int64_t FileReader::rows() const {
  int64_t n = 0;
  for (int64_t r : batch_rows_) n += r;
  return n;
}

Batch FileReader::read_batch(size_t i) const {
  const Block& blk = blocks_.at(i);
  const std::string what = "record batch " + std::to_string(i);
  const auto meta = read_at(static_cast<uint64_t>(blk.offset), static_cast<uint64_t>(blk.metadata_length), what);
  const size_t skip = load_le<uint32_t>(meta.data()) == kContinuation ? 8 : 4;
  const fb::Buffer mbuf{std::span<const uint8_t>(meta).subspan(skip), path_, what};
  const fb::Table msg = fb::Table::root(mbuf);
  const auto rb = msg.table(kMessageHeader);
  if (!rb) mbuf.fail("record batch message without a header");
  if (msg.i64(kMessageBodyLength) != blk.body_length) mbuf.fail("body length differs from the footer's block");
  if (rb->has(kBatchCompression)) mbuf.fail("compressed record batches are not supported (write with compression=None)");
  Batch batch;
  batch.rows = rb->i64(kBatchLength);
  batch.body = read_at(static_cast<uint64_t>(blk.offset) + static_cast<uint64_t>(blk.metadata_length),
                       static_cast<uint64_t>(blk.body_length), what + " body");
  const fb::Vector nodes = rb->vector(kBatchNodes), buffers = rb->vector(kBatchBuffers);
  uint32_t next_node = 0, next_buffer = 0;
  // The next field node: (length, null_count), no nulls allowed.
  auto node = [&](const std::string& column) {
    if (next_node >= nodes.size()) mbuf.fail("fewer field nodes than the schema needs");
    const size_t at = nodes.struct_at(next_node++, 16);
    const auto* p = mbuf.bytes.data() + at;
    const auto length = static_cast<int64_t>(load_le<uint64_t>(p)), nulls = static_cast<int64_t>(load_le<uint64_t>(p + 8));
    if (length < 0) mbuf.fail("column " + column + ": negative length");
    if (nulls != 0) mbuf.fail("column " + column + " holds " + std::to_string(nulls) + " null values");
    return length;
  };
  // The next buffer, checked against the body.
  auto buffer = [&](const std::string& column) -> std::span<const uint8_t> {
    if (next_buffer >= buffers.size()) mbuf.fail("fewer buffers than the schema needs");
    const size_t at = buffers.struct_at(next_buffer++, 16);
    const auto* p = mbuf.bytes.data() + at;
    const uint64_t off = load_le<uint64_t>(p), len = load_le<uint64_t>(p + 8);
    if (off > batch.body.size() || len > batch.body.size() - off)
      mbuf.fail("column " + column + ": a buffer lies outside the batch body (corrupt file)");
    return std::span<const uint8_t>(batch.body).subspan(off, len);
  };
  for (const Field& f : schema_) {
    Column col;
    const std::string name = shown_name(f.name);
    const int64_t length = node(name);
    if (length != batch.rows) mbuf.fail("column " + name + " has " + std::to_string(length) + " rows, the batch " +
                                        std::to_string(batch.rows));
    buffer(name);  // validity: unused, null_count is 0
    if (f.kind == TypeKind::Other || (f.kind != TypeKind::Int8 && f.children.at(0).kind != TypeKind::Int8)) {
      mbuf.fail("column " + f.describe() + ": only int8, list<int8> and fixed_size_list<int8> columns are read");
    }
    int64_t values_needed = length;
    if (f.kind == TypeKind::List) {
      const auto raw = buffer(name);
      if (static_cast<uint64_t>(length) + 1 > raw.size() / 4) mbuf.fail("column " + name + ": offsets buffer too short");
      col.offsets.resize(static_cast<size_t>(length + 1));
      for (size_t r = 0; r < col.offsets.size(); ++r) {
        col.offsets[r] = static_cast<int32_t>(load_le<uint32_t>(raw.data() + 4 * r));
        if (col.offsets[r] < 0 || (r > 0 && col.offsets[r] < col.offsets[r - 1]))
          mbuf.fail("column " + name + ": list offsets are not increasing at row " + std::to_string(r));
      }
      values_needed = col.offsets.back();
    } else if (f.kind == TypeKind::FixedSizeList) {
      if (f.list_size > 0 && static_cast<uint64_t>(length) > batch.body.size() / static_cast<uint64_t>(f.list_size))
        mbuf.fail("column " + name + ": more values than the batch body holds");
      values_needed = length * f.list_size;
    }
    if (f.kind != TypeKind::Int8) {
      const int64_t child = node(name + ".item");
      if (child < values_needed) mbuf.fail("column " + name + ": its values are shorter than the rows need");
      buffer(name);  // the child's validity
    }
    col.values = buffer(name);
    if (static_cast<int64_t>(col.values.size()) < values_needed)
      mbuf.fail("column " + name + ": data buffer holds " + std::to_string(col.values.size()) + " bytes, " +
                std::to_string(values_needed) + " needed");
    col.values = col.values.first(static_cast<size_t>(values_needed));
    batch.columns.push_back(std::move(col));
  }
  return batch;
}

}  // namespace mapfw::arrow
