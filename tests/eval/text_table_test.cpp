// eval::format_table and the text-table layout under it: columns sized by content.
#include <gtest/gtest.h>

#include <sstream>

#include "mapfw/eval/runner.hpp"
#include "mapfw/eval/text_table.hpp"

namespace mapfw::eval {
namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// Display column (in characters) at which `needle` ends in `line`.
size_t end_column(const std::string& line, const std::string& needle) {
  const size_t at = line.find(needle);
  EXPECT_NE(at, std::string::npos) << needle << " in " << line;
  return display_width(line.substr(0, at + needle.size()));
}

TEST(TextTable, SizesColumnsByTheirWidestCellInCharacters) {
  const std::string t = format_text_table({{"name", "n", "x"}, {"a-rather-long-name", "7", "1 ± 2"}, {"b", "12345", "±"}}, "l");
  EXPECT_EQ(t, "name                    n      x\n"
               "a-rather-long-name      7  1 ± 2\n"
               "b                   12345      ±\n");
  EXPECT_EQ(display_width("± é"), 3u);
  EXPECT_EQ(format_text_table({{"a", "b"}, {"x"}}, "ll"), "a  b\nx\n") << "no trailing spaces, short rows allowed";
}

TEST(FormatTable, LongSolverNamesKeepTheColumnsAligned) {
  TableRow shield, greedy;
  shield.solver = "mapfw-fast+shield";
  shield.agents = 16;
  shield.episodes = 8;
  shield.csr = {0.75, 0.321};
  shield.soc = {309.0, 12.5};
  greedy.solver = "greedy";
  greedy.agents = 128;
  greedy.episodes = 80;
  greedy.csr = {1.0, 0.0};
  greedy.soc = {12345.6, 1234.5};
  greedy.skipped = 2;
  const auto lines = lines_of(format_table({shield, greedy}));
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1].rfind("mapfw-fast+shield  ", 0), 0u) << lines[1];
  // Right-aligned numbers end under their headers, whatever the solver name's length.
  EXPECT_EQ(end_column(lines[0], "agents"), end_column(lines[1], " 16"));
  EXPECT_EQ(end_column(lines[0], "agents"), end_column(lines[2], " 128"));
  EXPECT_EQ(end_column(lines[0], "CSR"), end_column(lines[1], "0.750 ± 0.321"));
  EXPECT_EQ(end_column(lines[0], "CSR"), end_column(lines[2], "1.000 ± 0.000"));
  EXPECT_EQ(end_column(lines[0], "SoC"), end_column(lines[1], "309.0 ± 12.5"));
  EXPECT_EQ(end_column(lines[0], "SoC"), end_column(lines[2], "12345.6 ± 1234.5"));
  EXPECT_EQ(end_column(lines[0], "makespan"), end_column(lines[1], "0.0 ± 0.0"));
  EXPECT_NE(lines[2].find("0.0 ± 0.0  (2 skipped: instance not buildable)"), std::string::npos) << lines[2];
}

}  // namespace
}  // namespace mapfw::eval
