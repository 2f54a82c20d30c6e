// The project's one SHA-256 (core/sha256.hpp): published test vectors, incremental
// updates equal one call, and a file's digest equals what sha256sum prints.
#include <gtest/gtest.h>

#include <string>

#include "cli_runner.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/sha256.hpp"

namespace {

using mapfw::sha256_hex;

TEST(Sha256, PublishedTestVectors) {  // FIPS 180-2 examples
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256, PaddingAtEveryBlockBoundary) {  // values from sha256sum over runs of 'a'
  EXPECT_EQ(sha256_hex(std::string(55, 'a')), "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
  EXPECT_EQ(sha256_hex(std::string(56, 'a')), "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
  EXPECT_EQ(sha256_hex(std::string(63, 'a')), "7d3e74a05d7db15bce4ad9ec0658ea98e3f06eeecf16b4c6fff2da457ddc2f34");
  EXPECT_EQ(sha256_hex(std::string(64, 'a')), "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb");
  EXPECT_EQ(sha256_hex(std::string(65, 'a')), "635361c48bb9eab14198e76ea8ab7f1a41685d6ad62aa9146d301d4f17eb0ae0");
  EXPECT_EQ(sha256_hex(std::string(119, 'a')), "31eba51c313a5c08226adf18d4a359cfdfd8d2e816b13f4af952f7ea6584dcfb");
  EXPECT_EQ(sha256_hex(std::string(120, 'a')), "2f3d335432c70b580af0e8e1b3674a7c020d683aa5f73aaaedfdc55af904c21c");
}

TEST(Sha256, IncrementalUpdatesEqualOneCall) {
  std::string bytes(200000, '\0');
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 7 + i / 251);
  mapfw::Sha256 h;
  for (size_t at = 0; at < bytes.size(); at += 65537) h.update(std::string_view(bytes).substr(at, 65537));
  EXPECT_EQ(h.hex(), sha256_hex(bytes));
}

TEST(Sha256, FileDigestEqualsSha256sum) {
  const auto dir = mapfw::test::fresh_temp_dir("sha256");
  const auto path = dir / "bytes.bin";
  std::string bytes(150000, '\0');  // more than one read buffer
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>((i * 131) ^ (i >> 9));
  mapfw::test::write_file_bytes(path, bytes);
  const auto digest = mapfw::sha256_file(path.string());
  EXPECT_EQ(digest.bytes, bytes.size());
  const auto sum = mapfw::test::run_shell("sha256sum " + path.string());
  ASSERT_EQ(sum.code, 0) << sum.out;
  EXPECT_EQ(digest.sha256_hex, sum.out.substr(0, 64));
  EXPECT_TRUE(mapfw::is_sha256_hex(digest.sha256_hex));
  EXPECT_THROW(mapfw::sha256_file((dir / "missing").string()), mapfw::InputError);
}

TEST(Sha256, RecognisesOnlyWhatItWrites) {
  EXPECT_TRUE(mapfw::is_sha256_hex(sha256_hex("x")));
  EXPECT_FALSE(mapfw::is_sha256_hex("63935599b7a5ec02"));  // an FNV-1a checksum
  EXPECT_FALSE(mapfw::is_sha256_hex(std::string(64, 'A')));
  EXPECT_FALSE(mapfw::is_sha256_hex(std::string(63, 'a') + "g"));
  EXPECT_FALSE(mapfw::is_sha256_hex(""));
}

}  // namespace
