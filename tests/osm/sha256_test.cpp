// The project's one SHA-256 (osm/sha256.hpp): published test vectors, incremental
// updates equal one call, and a file's digest equals what sha256sum prints.
#include <gtest/gtest.h>

#include <string>

#include "cli_runner.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/osm/sha256.hpp"

namespace {

using mapfw::osm::sha256_hex;

TEST(Sha256, PublishedTestVectors) {  // FIPS 180-2 examples
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256, IncrementalUpdatesEqualOneCall) {
  std::string bytes(200000, '\0');
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 7 + i / 251);
  mapfw::osm::Sha256 h;
  for (size_t at = 0; at < bytes.size(); at += 65537) h.update(std::string_view(bytes).substr(at, 65537));
  EXPECT_EQ(h.hex(), sha256_hex(bytes));
}

TEST(Sha256, FileDigestEqualsSha256sum) {
  const auto dir = mapfw::test::fresh_temp_dir("sha256");
  const auto path = dir / "bytes.bin";
  std::string bytes(150000, '\0');  // more than one read buffer
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>((i * 131) ^ (i >> 9));
  mapfw::test::write_file_bytes(path, bytes);
  const auto digest = mapfw::osm::sha256_file(path.string());
  EXPECT_EQ(digest.bytes, bytes.size());
  const auto sum = mapfw::test::run_shell("sha256sum " + path.string());
  ASSERT_EQ(sum.code, 0) << sum.out;
  EXPECT_EQ(digest.sha256_hex, sum.out.substr(0, 64));
  EXPECT_TRUE(mapfw::osm::is_sha256_hex(digest.sha256_hex));
  EXPECT_THROW(mapfw::osm::sha256_file((dir / "missing").string()), mapfw::InputError);
}

TEST(Sha256, RecognisesOnlyWhatItWrites) {
  EXPECT_TRUE(mapfw::osm::is_sha256_hex(sha256_hex("x")));
  EXPECT_FALSE(mapfw::osm::is_sha256_hex("63935599b7a5ec02"));  // an FNV-1a checksum
  EXPECT_FALSE(mapfw::osm::is_sha256_hex(std::string(64, 'A')));
  EXPECT_FALSE(mapfw::osm::is_sha256_hex(std::string(63, 'a') + "g"));
  EXPECT_FALSE(mapfw::osm::is_sha256_hex(""));
}

}  // namespace
