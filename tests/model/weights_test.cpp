// Weight file: configuration sizes, round trip, and every way a file can be bad.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <set>

#include "mapfw/core/errors.hpp"
#include "mapfw/model/weights.hpp"

using namespace mapfw::model;

namespace {

std::string temp_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("mapfw_model_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

std::vector<char> slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void dump(const std::string& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Rewrites the trailing content hash so that a deliberately edited header is
// judged on its fields, not rejected as corrupt.
void rehash(std::vector<char>& bytes) {
  const uint64_t h = fnv1a64(bytes.data(), bytes.size() - 8);
  std::memcpy(bytes.data() + bytes.size() - 8, &h, 8);
}

std::string error_of(const std::string& path) {
  try {
    read_weights(path);
  } catch (const mapfw::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ModelConfig, ParameterCountsMatchTheRelease) {
  const ModelConfig small = ModelConfig::small(), base = ModelConfig::base(), tiny = ModelConfig::tiny();
  std::cout << "small: " << small.parameter_count() << " parameters, fast path " << small.fast_parameter_count()
            << "\nbase:  " << base.parameter_count() << " parameters\ntiny:  " << tiny.parameter_count()
            << " parameters, fast path " << tiny.fast_parameter_count() << "\n";
  // The release's own counts (reference/mapf-world-release.md §2.1).
  EXPECT_EQ(small.parameter_count(), 2847587);
  EXPECT_EQ(small.fast_parameter_count(), 1589440);
  EXPECT_EQ(base.parameter_count(), 4083427);
  for (const ModelConfig& c : {small, base, tiny}) {
    c.validate();
    EXPECT_EQ(Weights(c).parameter_count(), c.parameter_count()) << c.describe();
  }
}

TEST(ModelConfig, TensorShapesFollowTheContract) {
  const Weights w(ModelConfig::small());
  EXPECT_EQ(w.spec("fast.tok_emb").shape, (std::vector<int64_t>{67, 160}));
  EXPECT_EQ(w.spec("fast.pos_emb").shape, (std::vector<int64_t>{256, 160}));
  EXPECT_EQ(w.spec("backbone.4.attn.qkv.weight").shape, (std::vector<int64_t>{480, 160}));
  EXPECT_EQ(w.spec("backbone.0.mlp.proj.weight").shape, (std::vector<int64_t>{160, 640}));
  EXPECT_EQ(w.spec("world.sre.weight").shape, (std::vector<int64_t>{160, 3}));
  EXPECT_EQ(w.spec("world.3.mlp.fc.bias").shape, (std::vector<int64_t>{640}));
  EXPECT_EQ(w.spec("world.head.bias").shape, (std::vector<int64_t>{67}));
  EXPECT_FALSE(w.has("world.4.norm1.weight"));
  EXPECT_THROW(w.tensor("backbone.5.ln1.weight"), std::out_of_range);
}

TEST(ModelConfig, RejectsImpossibleSizes) {
  ModelConfig c = ModelConfig::tiny();
  c.backbone_heads = 3;  // 64 is not divisible by 3
  EXPECT_THROW(c.validate(), std::invalid_argument);
  EXPECT_THROW(ModelConfig::preset("huge"), std::invalid_argument);
  EXPECT_EQ(ModelConfig::preset("tiny"), ModelConfig::tiny());
}

TEST(WeightFile, RoundTripKeepsEveryValueAndTheHash) {
  Weights w = random_weights(ModelConfig::tiny(), 7);
  w.metadata = R"({"trained_steps": 0})";
  const std::string path = temp_path("roundtrip.mapfw");
  const std::string hash = write_weights(path, w);
  EXPECT_EQ(hash.size(), 16u);
  EXPECT_EQ(w.checksum(), hash);
  const Weights r = read_weights(path);
  EXPECT_EQ(r.config(), w.config());
  EXPECT_EQ(r.metadata, w.metadata);
  EXPECT_EQ(r.checksum(), hash);
  for (const TensorSpec& t : w.specs()) {
    const std::span<const float> a = w.tensor(t.name), b = r.tensor(t.name);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size_bytes()), 0) << t.name;
  }
  // The data region is 64-byte aligned in the file.
  EXPECT_EQ(reinterpret_cast<uintptr_t>(r.tensor("fast.pos_emb").data()) % 16, 0u);
}

// What the model's name (the SHA-256, computed in eval) is hashed over: every
// byte of the file as read; nothing for weights that were only written.
TEST(WeightFile, FileBytesAreTheFileAsRead) {
  Weights w = random_weights(ModelConfig::tiny(), 8);
  const std::string path = temp_path("file-bytes.mapfw");
  write_weights(path, w);
  EXPECT_TRUE(w.file_bytes().empty());
  std::ifstream in(path, std::ios::binary);
  const std::string on_disk((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const Weights r = read_weights(path);
  EXPECT_EQ(r.file_bytes().size(), on_disk.size());
  EXPECT_TRUE(r.file_bytes() == on_disk);
}

TEST(WeightFile, RandomInitIsDeterministicBySeed) {
  const Weights a = random_weights(ModelConfig::tiny(), 1), b = random_weights(ModelConfig::tiny(), 1),
                c = random_weights(ModelConfig::tiny(), 2);
  const auto ta = a.tensor("backbone.1.mlp.fc.weight"), tb = b.tensor("backbone.1.mlp.fc.weight"),
             tc = c.tensor("backbone.1.mlp.fc.weight");
  EXPECT_TRUE(std::equal(ta.begin(), ta.end(), tb.begin()));
  EXPECT_FALSE(std::equal(ta.begin(), ta.end(), tc.begin()));
  // GPT-2 style: sd 0.02 on the embeddings, norms at one.
  double sq = 0;
  for (float x : a.tensor("fast.tok_emb")) sq += x * x;
  EXPECT_NEAR(std::sqrt(sq / a.tensor("fast.tok_emb").size()), 0.02, 0.003);
  EXPECT_EQ(a.tensor("world.norm_f.weight")[5], 1.0f);
}

TEST(WeightFile, FlippedByteIsReportedAsCorruption) {
  Weights w = random_weights(ModelConfig::tiny(), 3);
  const std::string path = temp_path("corrupt.mapfw");
  write_weights(path, w);
  auto bytes = slurp(path);
  bytes[bytes.size() / 2] ^= 0x10;
  dump(path, bytes);
  const std::string err = error_of(path);
  EXPECT_NE(err.find("checksum mismatch"), std::string::npos) << err;
  EXPECT_NE(err.find(path), std::string::npos) << err;
}

TEST(WeightFile, VersionMismatchIsNamed) {
  Weights w = random_weights(ModelConfig::tiny(), 3);
  const std::string path = temp_path("version.mapfw");
  write_weights(path, w);
  auto bytes = slurp(path);
  const uint32_t future = kWeightVersion + 1;
  std::memcpy(bytes.data() + 8, &future, 4);
  rehash(bytes);
  dump(path, bytes);
  const std::string err = error_of(path);
  EXPECT_NE(err.find("version 3 is not supported"), std::string::npos) << err;
}

TEST(WeightFile, BadMagicTruncationAndMissingFile) {
  Weights w = random_weights(ModelConfig::tiny(), 3);
  const std::string path = temp_path("bad.mapfw");
  write_weights(path, w);
  auto bytes = slurp(path);
  auto truncated = bytes;
  truncated.resize(bytes.size() - 100);
  dump(path, truncated);
  EXPECT_NE(error_of(path).find("truncated"), std::string::npos) << error_of(path);
  bytes[0] = 'X';
  dump(path, bytes);
  EXPECT_NE(error_of(path).find("bad magic"), std::string::npos);
  EXPECT_NE(error_of(temp_path("absent.mapfw")).find("cannot open"), std::string::npos);
}

TEST(WeightFile, ConfigThatDisagreesWithTheTableIsRejected) {
  Weights w = random_weights(ModelConfig::tiny(), 3);
  const std::string path = temp_path("table.mapfw");
  write_weights(path, w);
  auto bytes = slurp(path);
  // config starts after magic(8) version(4) dtype(4) header_bytes(8) data_bytes(8);
  // field 5 is world_layers: claim no world blocks where the table has 1.
  const uint32_t none = 0;
  std::memcpy(bytes.data() + 32 + 5 * 4, &none, 4);
  rehash(bytes);
  dump(path, bytes);
  const std::string err = error_of(path);
  EXPECT_NE(err.find("tensor_count"), std::string::npos) << err;
  // A d_model the heads cannot split is a config error, named as such.
  bytes = slurp(path);
  const uint32_t odd = 63;
  std::memcpy(bytes.data() + 32 + 2 * 4, &odd, 4);
  rehash(bytes);
  dump(path, bytes);
  EXPECT_NE(error_of(path).find("model config"), std::string::npos) << error_of(path);
}

// ---- hostile headers: each refused by a check that did not exist before ----------

namespace {

// Byte position of tensor `index`'s offset field in a version-1 file's table.
size_t offset_field(const std::vector<char>& b, size_t index) {
  auto u32 = [&](size_t at) {
    uint32_t v;
    std::memcpy(&v, b.data() + at, 4);
    return v;
  };
  size_t p = 76;
  p += 4 + u32(p);  // metadata
  p += 4;           // tensor_count
  for (size_t i = 0;; ++i) {
    p += 4 + u32(p);           // name
    const uint32_t ndim = u32(p);
    p += 4 + 8 * size_t{ndim};  // dims
    if (i == index) return p;
    p += 8;
  }
}

std::vector<char> tiny_file(const std::string& path) {
  Weights w = random_weights(ModelConfig::tiny(), 5);
  write_weights(path, w);
  return slurp(path);
}

}  // namespace

TEST(WeightFile, TensorOffsetNearTwoTo64IsRefused) {
  // offset + size wrapped past 2^64 to a small number and passed the bounds check,
  // and the engine then read outside the file.
  const std::string path = temp_path("offset.mapfw");
  auto bytes = tiny_file(path);
  const uint64_t near_top = ~uint64_t{0} - 63;  // 64-byte aligned, 2^64 - 64
  std::memcpy(bytes.data() + offset_field(bytes, 2), &near_top, 8);
  rehash(bytes);
  dump(path, bytes);
  const std::string err = error_of(path);
  EXPECT_NE(err.find("tensor fast.ln_f.weight: offset 18446744073709551552 outside the data region"), std::string::npos)
      << err;
}

TEST(WeightFile, WidthTimesMlpRatioIsCheckedIn64Bits) {
  // d_model 2^20 x mlp_ratio 2^12 is 2^32: it wrapped to 0 in an int.
  const std::string path = temp_path("product.mapfw");
  auto bytes = tiny_file(path);
  const uint32_t d = 1u << 20, ratio = 1u << 12;
  std::memcpy(bytes.data() + 32 + 2 * 4, &d, 4);
  std::memcpy(bytes.data() + 32 + 7 * 4, &ratio, 4);
  rehash(bytes);
  dump(path, bytes);
  const std::string err = error_of(path);
  EXPECT_NE(err.find("d_model 1048576 exceeds 65536"), std::string::npos) << err;
  EXPECT_THROW(([] {
                 ModelConfig c = ModelConfig::tiny();
                 c.mlp_ratio = 1 << 12;
                 c.validate();
               }()),
               std::invalid_argument);
}

TEST(WeightFile, ConfigLargerThanTheFileIsRefusedBeforeAnyAllocation) {
  // 4096 backbone blocks of width 65536 in a 700 KB file: refused on the sizes
  // alone, before a tensor table of the claimed size is built.
  const std::string path = temp_path("huge.mapfw");
  auto bytes = tiny_file(path);
  const uint32_t layers = 4096, d = 65536, heads = 2;
  std::memcpy(bytes.data() + 32 + 2 * 4, &d, 4);
  std::memcpy(bytes.data() + 32 + 3 * 4, &layers, 4);
  std::memcpy(bytes.data() + 32 + 4 * 4, &heads, 4);
  rehash(bytes);
  dump(path, bytes);
  const std::string err = error_of(path);
  EXPECT_NE(err.find("bytes of parameters, more than the file's data region"), std::string::npos) << err;
}

TEST(WeightFile, FastOnlyModelsAreVersion2AndOurModelsStayVersion1) {
  const ModelConfig fast = ModelConfig::small().fast_only();
  EXPECT_EQ(Weights(fast).parameter_count(), ModelConfig::small().fast_parameter_count());
  EXPECT_FALSE(Weights(fast).has("world.tok_emb"));
  Weights w = random_weights(fast, 4);
  const std::string path = temp_path("fast-only.mapfw");
  write_weights(path, w);
  auto bytes = slurp(path);
  uint32_t version;
  std::memcpy(&version, bytes.data() + 8, 4);
  EXPECT_EQ(version, 2u);
  const Weights r = read_weights(path);
  EXPECT_EQ(r.config(), fast);
  EXPECT_FALSE(r.config().world);
  EXPECT_NE(r.config().describe().find("world none"), std::string::npos) << r.config().describe();
  // The release's SRE convention is a flag of version 2 too; our own models keep version 1.
  ModelConfig release = ModelConfig::tiny();
  release.sre = mapfw::tokens::SreConvention::Release;
  Weights rw = random_weights(release, 4);
  write_weights(path, rw);
  EXPECT_EQ(read_weights(path).config().sre, mapfw::tokens::SreConvention::Release);
  Weights ours = random_weights(ModelConfig::tiny(), 4);
  write_weights(path, ours);
  bytes = slurp(path);
  std::memcpy(&version, bytes.data() + 8, 4);
  EXPECT_EQ(version, 1u);
  // An unknown flag bit is refused by name.
  Weights again = random_weights(fast, 4);
  write_weights(path, again);
  bytes = slurp(path);
  const uint32_t flags = 1u << 7 | 1u;
  std::memcpy(bytes.data() + 76, &flags, 4);
  rehash(bytes);
  dump(path, bytes);
  EXPECT_NE(error_of(path).find("config.flags 129"), std::string::npos) << error_of(path);
}

// The one tensor table (tensor_table.hpp): the file's list, its order, and the
// two checkpoint namings all come from it, each name once.
TEST(TensorTable, FileOrderAndCheckpointNamesComeFromOneTable) {
  const ModelConfig c = ModelConfig::tiny();
  const auto file = tensor_entries(c, Naming::Mapfw);
  const auto specs = tensor_specs(c);
  ASSERT_EQ(file.size(), specs.size());
  for (size_t i = 0; i < file.size(); ++i) {
    EXPECT_EQ(file[i].name, specs[i].name);
    EXPECT_EQ(file[i].shape, specs[i].shape);
  }
  // The order version 1 fixed: the fast norm right after the fast embeddings, then the blocks.
  EXPECT_EQ(specs[0].name, "fast.tok_emb");
  EXPECT_EQ(specs[2].name, "fast.ln_f.weight");
  EXPECT_EQ(specs[3].name, "backbone.0.ln1.weight");
  EXPECT_EQ(specs.back().name, "world.head.bias");
  // A checkpoint lists the blocks before the fast norm, and its buffers.
  const auto release = tensor_entries(c, Naming::Release);
  EXPECT_EQ(release[2].name, "shared_backbone.0.ln_1.weight");
  std::set<std::string> names;
  size_t stored = 0;
  for (const auto& e : release) {
    EXPECT_TRUE(names.insert(e.name).second) << e.name << " appears twice";
    if (e.row->names[static_cast<size_t>(Naming::Mapfw)]) ++stored;
  }
  EXPECT_EQ(stored, specs.size());  // every tensor of ours has a release name
  EXPECT_EQ(tensor_name(TensorId::WorldQkv, 0, Naming::Release), "world_branch.0.attn.qkv_proj.weight");
  EXPECT_EQ(tensor_name(TensorId::BlockFcProj, 1, Naming::MapfGpt), "transformer.h.1.mlp.c_proj.weight");
  // MAPF-GPT names the fast path only: a world model's MAPF-GPT list is its fast path's.
  size_t gpt_stored = 0;
  for (const auto& e : tensor_entries(c, Naming::MapfGpt))
    if (e.row->names[static_cast<size_t>(Naming::Mapfw)]) ++gpt_stored;
  EXPECT_EQ(gpt_stored, tensor_specs(c.fast_only()).size());
  EXPECT_THROW(tensor_name(TensorId::WorldHead, 0, Naming::MapfGpt), std::invalid_argument);
  // The engine's binding by id reads the same storage as the name.
  const Weights w = random_weights(c, 3);
  EXPECT_EQ(w.tensor(TensorId::BlockQkv, 1).data(), w.tensor("backbone.1.attn.qkv.weight").data());
  EXPECT_EQ(w.spec(TensorId::WorldFcProj, 0).shape, (std::vector<int64_t>{64, 256}));
}
