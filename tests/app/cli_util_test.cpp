// The commands' one comma-list splitter (app/cli_util.hpp, split_list) and what is built on it:
// an empty list or an empty item anywhere is a usage error naming the option, never dropped.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "allocation_cap.hpp"
#include "cli_util.hpp"
#include "command_registry.hpp"
#include "test_files.hpp"

namespace {

using mapfw::app::CommandFailed;
using mapfw::app::parse_int_list;
using mapfw::app::split_list;

// The message and exit code of the CommandFailed that `f` throws ("" when it throws none).
template <class F>
std::pair<std::string, int> failure(F f) {
  try {
    f();
  } catch (const CommandFailed& e) {
    return {e.what(), exit_status(e.exit_code)};
  }
  return {"", 0};
}

TEST(SplitList, ItemsInOrder) {
  EXPECT_EQ(split_list("pibt", "--solver"), (std::vector<std::string>{"pibt"}));
  EXPECT_EQ(split_list("lacam,pibt,greedy", "--solver"), (std::vector<std::string>{"lacam", "pibt", "greedy"}));
  EXPECT_EQ(split_list(" a, b", "--x"), (std::vector<std::string>{" a", " b"}));  // spaces are the item's
}

TEST(SplitList, EmptyListAndEmptyItemsAreUsageErrors) {
  const auto empty = failure([] { split_list("", "--families"); });
  EXPECT_EQ(empty.first, "--families: empty list");
  EXPECT_EQ(empty.second, 2);
  for (const std::string text : {",", ",a", "a,", "a,,b", "a,b,"}) {
    const auto f = failure([&] { split_list(text, "--families"); });
    EXPECT_EQ(f.first, "--families: empty item in '" + text + "' (a comma list, e.g. a,b,c)") << text;
    EXPECT_EQ(f.second, 2) << text;
  }
}

TEST(ParseIntList, RangesAndTheSameEmptyItemRule) {
  EXPECT_EQ(parse_int_list("8,16,32", "--agents"), (std::vector<int>{8, 16, 32}));
  EXPECT_EQ(parse_int_list("0-3,7", "--seeds"), (std::vector<int>{0, 1, 2, 3, 7}));
  EXPECT_EQ(parse_int_list("-2", "--seeds"), (std::vector<int>{-2}));
  EXPECT_EQ(failure([] { parse_int_list("", "--agents"); }).first, "--agents: empty list");
  EXPECT_EQ(failure([] { parse_int_list("8,,16", "--agents"); }).first,
            "--agents: empty item in '8,,16' (a comma list, e.g. a,b,c)");
  const auto bad = failure([] { parse_int_list("8,x", "--agents"); });
  EXPECT_NE(bad.first.find("'x' is not an integer or range"), std::string::npos) << bad.first;
  EXPECT_EQ(bad.second, 2);
  EXPECT_NE(failure([] { parse_int_list("5-3", "--seeds"); }).first, "");
}

TEST(ParseIntList, ValuesAndLengthAreBoundedBeforeAnyIsStored) {
  using mapfw::app::Bound;
  const Bound seeds{0, INT32_MAX};
  // A range up to INT_MAX ends there (the loop once overflowed and never stopped).
  EXPECT_EQ(parse_int_list("2147483645-2147483647", "--seeds", seeds), (std::vector<int>{2147483645, 2147483646, 2147483647}));
  {
    // 2^31 values are refused by their count: nothing of that size is ever allocated.
    mapfw::test::AllocationCap cap(1 << 20);
    const auto f = failure([&] { parse_int_list("0-2147483647", "--seeds", seeds); });
    EXPECT_EQ(f.first, "--seeds: '0-2147483647' holds more than 100000 values");
    EXPECT_EQ(f.second, 2);
    EXPECT_NE(failure([&] { parse_int_list("0-60000,0-60000", "--seeds", seeds); }).first.find("more than 100000"),
              std::string::npos);
  }
  EXPECT_EQ(parse_int_list("0-99999", "--seeds", seeds).size(), 100000u);
  EXPECT_EQ(failure([] { parse_int_list("8,0", "--agents", mapfw::app::kAgentsBound); }).first,
            "--agents: '0' lies outside 1..100000");
  EXPECT_EQ(failure([] { parse_int_list("99999999999", "--seeds", {0, INT32_MAX}); }).first,
            "--seeds: '99999999999' lies outside 0..2147483647");
}

TEST(WholeInt64, WholeTextOnly) {
  EXPECT_EQ(mapfw::app::whole_int64("42"), 42);
  EXPECT_EQ(mapfw::app::whole_int64("9000000000"), 9000000000LL);  // beyond int
  EXPECT_FALSE(mapfw::app::whole_int64("42x"));
  EXPECT_FALSE(mapfw::app::whole_int64(""));
  EXPECT_FALSE(mapfw::app::whole_int64("99999999999999999999"));
}

TEST(PickMap, FirstByDefaultElseByNameElseAUsageError) {
  mapfw::test::TempDir dir;
  const std::string path = dir.write("maps.yaml", "a: |-\n  ..\n  ..\nb: |-\n  .#\n  ..\n");
  EXPECT_EQ(mapfw::app::pick_map(path, "--maps", "").name, "a");
  const mapfw::MapSpec b = mapfw::app::pick_map(path, "--maps", "b");
  EXPECT_EQ(b.name, "b");
  EXPECT_EQ(b.grid.rows(), 2);
  const auto missing = failure([&] { mapfw::app::pick_map(path, "--maps", "c"); });
  EXPECT_EQ(missing.first, "--map-name: no map 'c' in " + path);
  EXPECT_EQ(missing.second, 2);
}

}  // namespace
