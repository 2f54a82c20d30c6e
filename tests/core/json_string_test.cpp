// core's one JSON string literal writer (json_string.hpp): quotes, backslashes and control
// characters are escaped, everything else (UTF-8 included) passes through as it is.
#include <gtest/gtest.h>

#include <string>

#include "mapfw/core/json_string.hpp"

namespace {

using mapfw::json_string;

TEST(JsonString, QuotesAndEscapes) {
  EXPECT_EQ(json_string(""), "\"\"");
  EXPECT_EQ(json_string("random-20x20"), "\"random-20x20\"");
  EXPECT_EQ(json_string("a\"b"), "\"a\\\"b\"");
  EXPECT_EQ(json_string("C:\\maps"), "\"C:\\\\maps\"");
}

TEST(JsonString, ControlCharactersAreKeptAsUnicodeEscapes) {
  EXPECT_EQ(json_string("a\nb\tc"), "\"a\\u000ab\\u0009c\"");
  EXPECT_EQ(json_string(std::string("x\0y", 3)), "\"x\\u0000y\"");
  EXPECT_EQ(json_string("\x1f"), "\"\\u001f\"");
}

TEST(JsonString, NonAsciiBytesPassThrough) {
  EXPECT_EQ(json_string("Töölö"), "\"Töölö\"");
  EXPECT_EQ(json_string("\x7f"), "\"\x7f\"");
}

}  // namespace
