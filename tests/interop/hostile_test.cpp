// Hostile ZIP archives and pickles (issue 30): small crafted inputs that once cost work or
// memory out of proportion to their size, refused in bounded time and memory with a message
// that names the problem and shows foreign bytes escaped. The allocation cap (tests/
// allocation_cap.hpp) turns "allocates far more than the input justifies" into a failure.
#include <gtest/gtest.h>

#include <cstring>
#include <span>
#include <utility>
#include <vector>
#include <fstream>
#include <string>

#include "allocation_cap.hpp"
#include "mapfw/core/crc32.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/foreign_text.hpp"
#include "mapfw/interop/checkpoint.hpp"
#include "mapfw/interop/pickle.hpp"
#include "mapfw/interop/token_lines.hpp"
#include "mapfw/interop/torch_file.hpp"
#include "mapfw/interop/zip_store.hpp"
#include "test_files.hpp"
#include "input_error_of.hpp"

namespace mapfw::interop {
namespace {

template <class T>
void put(std::string& out, T v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

// A central directory entry (APPNOTE 4.3.12) for a STORED entry of `size` bytes whose local
// header is at `header`.
std::string central_entry(const std::string& name, uint32_t crc, uint32_t size, uint32_t header) {
  std::string e;
  put<uint32_t>(e, 0x02014b50);
  put<uint16_t>(e, 20);
  put<uint16_t>(e, 20);
  put<uint16_t>(e, 0);
  put<uint16_t>(e, 0);  // STORED
  put<uint16_t>(e, 0);
  put<uint16_t>(e, 0x21);
  put<uint32_t>(e, crc);
  put<uint32_t>(e, size);
  put<uint32_t>(e, size);
  put<uint16_t>(e, static_cast<uint16_t>(name.size()));
  put<uint16_t>(e, 0);
  put<uint16_t>(e, 0);
  put<uint16_t>(e, 0);
  put<uint16_t>(e, 0);
  put<uint32_t>(e, 0);
  put<uint32_t>(e, header);
  return e + name;
}

// `local` (local headers and data, from a ZipWriter's output) followed by a central
// directory of `entries` and its end record.
std::string with_directory(const std::string& local, const std::string& entries, uint16_t count) {
  std::string out = local + entries;
  put<uint32_t>(out, 0x06054b50);
  put<uint16_t>(out, 0);
  put<uint16_t>(out, 0);
  put<uint16_t>(out, count);
  put<uint16_t>(out, count);
  put<uint32_t>(out, static_cast<uint32_t>(entries.size()));
  put<uint32_t>(out, static_cast<uint32_t>(local.size()));
  put<uint16_t>(out, 0);
  return out;
}

// The local part (headers and data) of an archive holding one entry `name` of `data`.
std::string local_part(const std::string& name, const std::string& data) {
  ZipWriter w;
  w.add(name, data);
  const std::string whole = w.finish();
  return whole.substr(0, whole.rfind("PK\x01\x02"));
}

TEST(HostileZip, EntriesSharingOnePayloadAreRefusedBeforeTheirCrc) {
  // Many directory entries naming one 64 KB payload: before, each cost a CRC of the whole
  // payload (work = entries x payload, unbounded by the file); now the overlap is refused.
  const std::string payload(65536, 'x');
  const std::string local = local_part("a/data/0", payload);
  const uint32_t crc = crc32(payload);
  std::string entries;
  const int n = 1000;
  for (int i = 0; i < n; ++i) entries += central_entry("a/data/" + std::to_string(i), crc, 65536, 0);
  const std::string hostile = with_directory(local, entries, n);
  const std::string what = test::input_error_of([&] { ZipReader(hostile, "many.zip"); });
  EXPECT_NE(what.find("share bytes"), std::string::npos) << what;
  EXPECT_EQ(what.rfind("many.zip: ", 0), 0u) << what;
  // One entry over the same bytes is a fine archive.
  const ZipReader one(with_directory(local, central_entry("a/data/0", crc, 65536, 0), 1), "one.zip");
  EXPECT_EQ(one.data(one.entries().at(0)), payload);
}

TEST(HostileZip, ANameGivenTwiceIsRefused) {
  ZipWriter w;
  w.add("a/data/0", "first");
  w.add("a/data/0", "second");
  const std::string what = test::input_error_of([&] { ZipReader(w.finish(), "twice.zip"); });
  EXPECT_NE(what.find("appears twice"), std::string::npos) << what;
}

TEST(HostileZip, ForeignBytesInNamesAreEscapedAndCut) {
  // A compressed entry is refused naming it; its name holds a terminal escape and 10 KB.
  const std::string name = "a/\x1b[31mred" + std::string(10000, 'n');
  std::string local = local_part(name, "data");
  std::string entry = central_entry(name, crc32("data"), 4, 0);
  entry[10] = 8;  // method: deflate
  const std::string what = test::input_error_of([&] { ZipReader(with_directory(local, entry, 1), "esc.zip"); });
  EXPECT_NE(what.find("is compressed"), std::string::npos) << what;
  EXPECT_EQ(what.find('\x1b'), std::string::npos) << "the escape byte reached the message";
  EXPECT_NE(what.find("\\x1b[31mred"), std::string::npos) << what;
  EXPECT_LT(what.size(), 400u) << what.size();
}

TEST(HostilePickle, OneByteValuesAreBoundedByTheInputSize) {
  // 1 MB of one-byte opcodes: before, `N` made a 256-byte value each (282 MB for 1 MB) and the
  // stack alone asked for a 16 MB block; now at most a quarter of the bytes become values.
  for (const char op : std::string("N]})\x88")) {
    std::string bytes = "\x80\x02" + std::string(1 << 20, op) + ".";
    test::AllocationCap cap(12u << 20);
    const std::string what = test::input_error_of([&] { read_pickle(bytes, "flood.pkl"); });
    EXPECT_NE(what.find("the bound for 1048579 bytes of pickle"), std::string::npos) << int(op) << ": " << what;
  }
}

TEST(HostilePickle, MemoEntriesAreBoundedByTheInputSize) {
  std::string bytes = "\x80\x02]" + std::string(1 << 20, '\x94') + ".";  // MEMOIZE a million times
  test::AllocationCap cap(12u << 20);
  const std::string what = test::input_error_of([&] { read_pickle(bytes, "memo.pkl"); });
  EXPECT_NE(what.find("memo entries"), std::string::npos) << what;
  // LONG_BINPUT over one key is one entry, however often.
  std::string same = "\x80\x02]";
  for (int i = 0; i < 100000; ++i) same += std::string("r\x07\x00\x00\x00", 5);
  EXPECT_EQ(read_pickle(same + ".", "same.pkl")->kind, PyValue::Kind::List);
}

TEST(HostilePickle, MarksAreBoundedByTheInputSize) {
  std::string bytes = "\x80\x02" + std::string(1 << 20, '(') + ".";
  test::AllocationCap cap(12u << 20);
  const std::string what = test::input_error_of([&] { read_pickle(bytes, "marks.pkl"); });
  EXPECT_NE(what.find("open MARKs"), std::string::npos) << what;
}

TEST(HostilePickle, AContainerHoldingItselfIsRefused) {
  // EMPTY_LIST, DUP, APPEND: a list inside itself (a reference cycle that shared ownership
  // would never free); and a cycle through a tuple and the memo.
  EXPECT_NE(test::input_error_of([] { read_pickle("\x80\x02]2a.", "cycle.pkl"); }).find("holds itself"), std::string::npos);
  EXPECT_NE(test::input_error_of([] { read_pickle("\x80\x02]q\x01h\x01\x85" "a.", "cycle2.pkl"); }).find("holds itself"),
            std::string::npos);
  // Sharing without a cycle is fine: one list twice in another.
  const PyRef v = read_pickle("\x80\x02]]q\x01" "ah\x01" "a.", "shared.pkl");
  ASSERT_EQ(v->items.size(), 2u);
  EXPECT_EQ(v->items[0], v->items[1]);
}

TEST(HostilePickle, ForeignNamesInMessagesAreEscapedAndCut) {
  // STACK_GLOBAL of a 100 KB module name holding a terminal escape.
  const std::string module = "\x1b]0;pwned\x07" + std::string(100000, 'm');
  std::string bytes = "\x80\x02X";
  put<uint32_t>(bytes, static_cast<uint32_t>(module.size()));
  bytes += module;
  bytes += "X";
  put<uint32_t>(bytes, 4);
  bytes += "name\x93.";
  const PyRef v = read_pickle(bytes, "global.pkl");
  ASSERT_EQ(v->kind, PyValue::Kind::Global);
  const std::string shown = v->type_name();
  EXPECT_EQ(shown.find('\x1b'), std::string::npos);
  EXPECT_NE(shown.find("\\x1b]0;pwned\\x07"), std::string::npos) << shown;
  EXPECT_LT(shown.size(), 400u);
}

// 255 tokens "1 1 ... 1 " and then `last`, as one line.
std::string token_line(const std::string& last) {
  std::string line;
  for (int i = 0; i < 255; ++i) line += "1 ";
  return line + last;
}

std::string token_error(const std::string& text) {
  test::TempDir dir;
  const std::string path = dir.file("tokens.txt");
  {
    std::ofstream out(path, std::ios::binary);
    out << text;
  }
  return test::input_error_of([&] { read_token_lines(path); });
}

TEST(HostileTokenLines, EveryByteOfAFieldIsADigit) {
  EXPECT_EQ(token_error(token_line("66") + "\n\n" + token_line("0") + "\r\n"), "");
  // An embedded NUL (strtol stopped at it and took "1"), a NUL as a field of its own (read
  // as 0), a sign, trailing letters and a form feed: each names line and column.
  const std::string nul = token_error("\n" + token_line(std::string("1\0", 2)) + "\n");
  EXPECT_NE(nul.find("tokens.txt:2: column 512: byte '\\x00' in token 256"), std::string::npos) << nul;
  const std::string lone = token_error(token_line(std::string("\0", 1)));
  EXPECT_NE(lone.find(":1: column 511: byte '\\x00'"), std::string::npos) << lone;
  EXPECT_NE(token_error(token_line("+5")).find("column 511: byte '+'"), std::string::npos);
  EXPECT_NE(token_error(token_line("5x")).find("column 512: byte 'x'"), std::string::npos);
  EXPECT_NE(token_error(token_line("5\f")).find("column 512: byte '\\x0c'"), std::string::npos);
  EXPECT_NE(token_error(token_line("67")).find("column 511: token 256 '67' is not an id in 0..66"), std::string::npos);
  EXPECT_NE(token_error(token_line("99999999999999999999999")).find("is not an id"), std::string::npos);
  EXPECT_NE(token_error(token_line("1 1")).find("column 513: more than 256 tokens"), std::string::npos);
}

TEST(HostileCheckpoint, TheStateDictIsCheckedWholeBeforeAnyWeightsAreBuilt) {
  // model_args of a 64-layer, 4096-wide network over an empty state dict: a few hundred bytes
  // that once made `model import` allocate the whole network before it said "missing tensor".
  PickleWriter p;
  p.begin_dict(false);
  p.str("model");
  p.begin_dict(true);
  p.end_dict();
  p.str("model_args");
  p.begin_dict(false);
  for (const auto& [key, value] : std::vector<std::pair<std::string, int>>{
           {"n_layer", 64}, {"n_head", 16}, {"n_embd", 4096}, {"block_size", 256}, {"vocab_size", 67}}) {
    p.str(key);
    p.integer(value);
  }
  p.str("bias");
  p.boolean(false);
  p.end_dict();
  p.end_dict();
  test::TempDir dir;
  write_torch_file(dir.file("tiny.pt"), p.finish(), {});
  test::AllocationCap cap(64u << 20);
  const std::string e = test::input_error_of([&] { import_checkpoint(dir.file("tiny.pt"), CheckpointFormat::MapfGpt); });
  EXPECT_NE(e.find("missing tensor transformer.wte.weight"), std::string::npos) << e;
  EXPECT_LT(cap.largest_request(), size_t{1} << 20) << "sized something from model_args";
}

TEST(HostileCheckpoint, AViewThatRepeatsOneElementIsRefusedBeforeItIsRead) {
  // One float stored, seen as [2^28] with stride 0: a 1 GB read from a file of a few hundred bytes.
  const std::string pkl("\x80\x02" "ctorch._utils\n_rebuild_tensor_v2\n((X\x07\x00\x00\x00" "storage"
                        "ctorch\nFloatStorage\nX\x01\x00\x00\x00" "0" "X\x03\x00\x00\x00" "cpu" "K\x01tQ"
                        "K\x00J\x00\x00\x00\x10\x85K\x00\x85\x89tR.",
                        102);
  test::TempDir dir;
  const float one = 1.0f;
  write_torch_file(dir.file("repeat.pt"), pkl, {{"0", std::span<const float>(&one, 1)}});
  const TorchFile file = TorchFile::read(dir.file("repeat.pt"));
  ASSERT_EQ(file.root().kind, PyValue::Kind::Tensor);
  test::AllocationCap cap(64u << 20);
  const std::string e = test::input_error_of([&] { file.floats(file.root().tensor, "w"); });
  EXPECT_NE(e.find("tensor w has 268435456 elements, more than its storage's 1"), std::string::npos) << e;
}

TEST(ForeignText, EscapesAndCuts) {
  EXPECT_EQ(foreign_text("plain name"), "'plain name'");
  EXPECT_EQ(foreign_text(std::string("a\0b\n'\\", 6)), "'a\\x00b\\x0a\\'\\\\'");
  EXPECT_EQ(foreign_text("\xff\xfe"), "'\\xff\\xfe'");
  EXPECT_EQ(foreign_text(std::string(100, 'x'), 4), "'xxxx'... (100 bytes)");
  EXPECT_EQ(shown_name("transformer.wte.weight"), "transformer.wte.weight");
  EXPECT_EQ(shown_name("a b'c"), "a b'c");
  EXPECT_EQ(shown_name("a\tb"), "'a\\x09b'");
  EXPECT_EQ(shown_name(std::string(70, 'n')), "'" + std::string(64, 'n') + "'... (70 bytes)");
}

}  // namespace
}  // namespace mapfw::interop
