// core's one CSV field writer (csv_field.hpp): plain text as it is, a field holding a comma,
// quote or newline quoted with its quotes doubled, so a CSV reader gets the text back.
#include <gtest/gtest.h>

#include "mapfw/core/csv_field.hpp"

namespace {

using mapfw::csv_field;

TEST(CsvField, PlainTextIsLeftAsItIs) {
  EXPECT_EQ(csv_field(""), "");
  EXPECT_EQ(csv_field("mapfw-slow2 [mapfw-xoshiro]"), "mapfw-slow2 [mapfw-xoshiro]");
  EXPECT_EQ(csv_field("café"), "café");
}

TEST(CsvField, CommasQuotesAndNewlinesAreQuoted) {
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(csv_field("\""), "\"\"\"\"");
}

}  // namespace
