// The ZIP and pickle layers on their own: round trips of what the writers emit,
// and hostile archives and pickles refused with an error (never a crash).
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <vector>

#include "test_files.hpp"
#include "mapfw/core/crc32.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/interop/pickle.hpp"
#include "mapfw/interop/torch_file.hpp"
#include "mapfw/interop/zip_store.hpp"

namespace mapfw::interop {
namespace {

TEST(Zip, WrittenArchivesReadBackAligned) {
  ZipWriter w;
  w.add("a/data.pkl", "pickle bytes");
  w.add("a/data/0", std::string(100, 'x'));
  const std::string bytes = w.finish();
  ZipReader r(bytes, "mem.zip");
  ASSERT_EQ(r.entries().size(), 2u);
  EXPECT_EQ(r.data(*r.find("a/data.pkl")), "pickle bytes");
  EXPECT_EQ(r.find("a/data/0")->data_offset % 64, 0u);
  EXPECT_EQ(r.data(*r.find("a/data/0")), std::string(100, 'x'));
  EXPECT_EQ(crc32("123456789"), 0xCBF43926u);  // the standard check value
}

TEST(Zip, DamagedArchivesAreRefused) {
  ZipWriter w;
  w.add("a/data.pkl", "pickle bytes");
  const std::string good = w.finish();
  std::string flipped = good;
  flipped[70] ^= 1;  // inside the entry's data
  EXPECT_THROW(ZipReader(flipped, "x"), InputError);
  EXPECT_THROW(ZipReader(good.substr(0, good.size() - 30), "x"), InputError);
  // A central directory entry pointing its local header near 2^32.
  std::string far = good;
  const size_t cd = far.rfind("PK\x01\x02");
  const uint32_t huge = 0xfffffff0u;
  std::memcpy(far.data() + cd + 42, &huge, 4);
  EXPECT_THROW(ZipReader(far, "x"), InputError);
}

// The checkpoint is written through AtomicFile: a temporary of its own, not the fixed
// "<path>.tmp" that another writer (or anything left there) shares.
TEST(TorchFile, WritingIgnoresWhatLiesAtPathDotTmp) {
  test::TempDir dir;
  const std::string path = dir.file("model.pt");
  std::filesystem::create_directory(path + ".tmp");  // a folder where a fixed temporary name would go
  PickleWriter p;
  p.none();
  const std::vector<float> data = {1.0f, -2.5f};
  write_torch_file(path, p.finish(), {{"0", std::span<const float>(data)}});
  const TorchFile f = TorchFile::read(path);
  EXPECT_EQ(f.root().kind, PyValue::Kind::None);
  EXPECT_TRUE(std::filesystem::is_directory(path + ".tmp"));  // left as it was
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) names.push_back(e.path().filename().string());
  EXPECT_EQ(names.size(), 2u);  // model.pt and the folder: no temporary left behind
}

TEST(Pickle, WriterOutputReadsBack) {
  PickleWriter p;
  p.begin_dict(false);
  p.str("n");
  p.integer(-5);
  p.str("big");
  p.integer(int64_t{1} << 40);
  p.str("x");
  p.real(0.25);
  p.str("flag");
  p.boolean(true);
  p.str("list");
  p.begin_list();
  p.str("a");
  p.none();
  p.end_list();
  p.str("model");
  p.begin_dict(true);
  p.str("w");
  p.tensor("FloatStorage", "0", {3, 4});
  p.end_dict();
  p.end_dict();
  const PyRef v = read_pickle(p.finish(), "mem");
  ASSERT_EQ(v->kind, PyValue::Kind::Dict);
  EXPECT_EQ(v->get("n")->i, -5);
  EXPECT_EQ(v->get("big")->i, int64_t{1} << 40);
  EXPECT_EQ(v->get("x")->f, 0.25);
  EXPECT_TRUE(v->get("flag")->b);
  EXPECT_EQ(v->get("list")->items.size(), 2u);
  const PyValue* t = v->get("model")->get("w");
  ASSERT_NE(t, nullptr);
  ASSERT_EQ(t->kind, PyValue::Kind::Tensor);
  EXPECT_EQ(t->tensor.shape, (std::vector<int64_t>{3, 4}));
  EXPECT_EQ(t->tensor.stride, (std::vector<int64_t>{4, 1}));
  EXPECT_EQ(t->tensor.storage_numel, 12);
}

TEST(Pickle, HostileInputIsRefusedNotExecuted) {
  // os.system('x'): a REDUCE of a callable we do not know is only an opaque value.
  const PyRef v = read_pickle(std::string("\x80\x02" "cos\nsystem\nX\x01\x00\x00\x00x\x85R.", 22), "mem");  // 22 bytes: 4 of them NUL
  EXPECT_EQ(v->kind, PyValue::Kind::Call);
  EXPECT_EQ(v->s, "os.system");
  EXPECT_THROW(read_pickle("\x80\x02X\xff\xff\xff\x7f", "mem"), InputError);   // a length past the end
  EXPECT_THROW(read_pickle("\x80\x02h\x05.", "mem"), InputError);              // memo never stored
  EXPECT_THROW(read_pickle("\x80\x02(", "mem"), InputError);                   // no STOP
  EXPECT_THROW(read_pickle("\x80\x02" "a.", "mem"), InputError);                // APPEND on an empty stack
  EXPECT_THROW(read_pickle("\x80\x02\xff.", "mem"), InputError);               // unknown opcode
  // 200,000 nested lists: built and destroyed without recursion. A pickle may make a value
  // per 4 bytes (hostile_test.cpp), so FRAME opcodes (9 bytes, no value) pad it to the size
  // that justifies so many.
  std::string deep = "\x80\x02";
  for (int i = 0; i < 45000; ++i) deep += std::string("\x95\0\0\0\0\0\0\0\0", 9);
  for (int i = 0; i < 200000; ++i) deep += "]";
  for (int i = 0; i < 199999; ++i) deep += "a";
  deep += ".";
  EXPECT_EQ(read_pickle(deep, "mem")->kind, PyValue::Kind::List);
}

}  // namespace
}  // namespace mapfw::interop
