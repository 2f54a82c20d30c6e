// core's one little-endian reader/writer and CRC-32 (byte_io.hpp, crc32.hpp): the
// bytes every binary format is made of, whatever the host's byte order.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "mapfw/core/byte_io.hpp"
#include "mapfw/core/crc32.hpp"

namespace mapfw {
namespace {

TEST(ByteIo, ScalarsAreStoredLeastSignificantByteFirst) {
  std::string out;
  ByteWriter w(out);
  w.put<uint16_t>(0x0102);
  w.put<uint32_t>(0x03040506u);
  w.put<uint64_t>(0x0708090a0b0c0d0eull);
  w.put<int32_t>(-2);
  w.put<float>(1.0f);  // 0x3f800000
  w.put_n(0x112233, 3);
  EXPECT_EQ(out, std::string("\x02\x01\x06\x05\x04\x03\x0e\x0d\x0c\x0b\x0a\x09\x08\x07"
                             "\xfe\xff\xff\xff\x00\x00\x80\x3f\x33\x22\x11",
                             25));
  w.patch<uint16_t>(0, 0xa0b0);
  EXPECT_EQ(out.substr(0, 2), "\xb0\xa0");
}

TEST(ByteIo, ReadsGiveBackWhatWasWrittenIntoAnyByteContainer) {
  std::vector<uint8_t> bytes;
  ByteWriter w(bytes);
  w.put<uint8_t>(7);
  w.put<int64_t>(-1234567890123ll);
  w.put<double>(-0.5);
  w.bytes("abc");
  ByteReader r(bytes.data(), bytes.size());
  EXPECT_EQ(r.get<uint8_t>(), 7);
  EXPECT_EQ(r.get<int64_t>(), -1234567890123ll);
  EXPECT_EQ(r.get<double>(), -0.5);
  EXPECT_EQ(r.bytes(3), "abc");
  EXPECT_EQ(r.remaining(), 0u);
  EXPECT_EQ(r.get_at<uint64_t>(1), static_cast<uint64_t>(-1234567890123ll));
  EXPECT_EQ(r.get_n_at(0, 1), 7u);
  EXPECT_EQ(load_le<uint16_t>("\x34\x12"), 0x1234);
}

TEST(ByteIo, AReadPastTheEndCallsTheFormatsHandlerWithWhereItWas) {
  const std::string bytes("\x01\x02\x03", 3);
  uint64_t seen_at = 0, seen_n = 0;
  ByteReader r(bytes, [&](uint64_t at, uint64_t n) {
    seen_at = at, seen_n = n;
    throw std::runtime_error("format's own error");
  });
  EXPECT_EQ(r.get<uint16_t>(), 0x0201);
  EXPECT_THROW(r.get<uint16_t>(), std::runtime_error);
  EXPECT_EQ(seen_at, 2u);
  EXPECT_EQ(seen_n, 2u);
  EXPECT_EQ(r.pos(), 2u);  // a failed read moves nothing
  // Offsets from a file can be anything: no sum that wraps lets one through.
  EXPECT_FALSE(r.fits(~uint64_t{0}, 2));
  EXPECT_FALSE(r.fits(1, ~uint64_t{0}));
  EXPECT_THROW(r.bytes_at(1, ~uint64_t{0}), std::runtime_error);
}

TEST(ByteIo, WithoutAHandlerAReadPastTheEndIsOutOfRange) {
  ByteReader r(std::string_view("\x01", 1));
  EXPECT_THROW(r.get<uint32_t>(), std::out_of_range);
  EXPECT_THROW(r.seek(2), std::out_of_range);
  r.seek(1);
  EXPECT_EQ(r.remaining(), 0u);
}

TEST(ByteIo, NarrowingKeepsLaterReadsInsideADeclaredSize) {
  const std::string bytes(16, '\x01');
  ByteReader r(bytes);
  r.skip(6);
  r.narrow(8);
  EXPECT_EQ(r.get<uint16_t>(), 0x0101);
  EXPECT_THROW(r.get<uint8_t>(), std::out_of_range);
  r.narrow(4);  // the position now lies past the end: every read fails
  EXPECT_EQ(r.remaining(), 0u);
  EXPECT_THROW(r.get<uint8_t>(), std::out_of_range);
}

TEST(Crc32, MatchesZlibAndContinues) {
  EXPECT_EQ(crc32("123456789"), 0xCBF43926u);  // the standard check value
  EXPECT_EQ(crc32(""), 0u);
  EXPECT_EQ(crc32("6789", crc32("12345")), crc32("123456789"));
  const std::vector<uint8_t> b = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc32(b), 0xCBF43926u);
}

}  // namespace
}  // namespace mapfw
