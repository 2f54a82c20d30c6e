// core's comma-list splitter, shared by the commands, the trainer's options and the OSM box parser.
#include "mapfw/core/comma_list.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace mapfw {
namespace {

std::string error_of(const std::string& text) {
  try {
    split_comma_list(text, "--shards");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(CommaList, ItemsInOrderSpacesIncluded) {
  EXPECT_EQ(split_comma_list("a", "--x"), (std::vector<std::string>{"a"}));
  EXPECT_EQ(split_comma_list("a,b c,d", "--x"), (std::vector<std::string>{"a", "b c", "d"}));
  EXPECT_EQ(split_comma_list(" a, b", "--x"), (std::vector<std::string>{" a", " b"}));
}

TEST(CommaList, EmptyListOrItemNamesTheOptionAndTheList) {
  EXPECT_EQ(error_of(""), "--shards: empty list");
  for (const std::string text : {",", ",a", "a,", "a,,b"})
    EXPECT_EQ(error_of(text), "--shards: empty item in '" + text + "' (a comma list, e.g. a,b,c)") << text;
}

}  // namespace
}  // namespace mapfw
