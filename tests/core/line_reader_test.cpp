#include "mapfw/core/line_reader.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "mapfw/core/errors.hpp"

namespace mapfw {
namespace {

std::vector<std::string> lines_of(const std::string& text, size_t cap = 100) {
  std::istringstream in(text);
  std::vector<std::string> out;
  std::string line;
  for (int n = 1; read_line_capped(in, line, cap, "t", n); ++n) out.push_back(line);
  return out;
}

TEST(LineReader, ReadsAsGetlineDoes) {
  EXPECT_EQ(lines_of("a\nbb\n\nccc"), (std::vector<std::string>{"a", "bb", "", "ccc"}));
  EXPECT_EQ(lines_of("a\n"), (std::vector<std::string>{"a"}));
  EXPECT_TRUE(lines_of("").empty());
  EXPECT_EQ(lines_of("\n"), (std::vector<std::string>{""}));
}

TEST(LineReader, ALineAtTheCapIsReadAndOnePastItIsRefusedNamingTheLine) {
  EXPECT_EQ(lines_of(std::string(10, 'x') + "\n", 10), (std::vector<std::string>{std::string(10, 'x')}));
  try {
    lines_of("ok\n" + std::string(11, 'x') + "\n", 10);
    ADD_FAILURE() << "an 11-byte line passed a cap of 10";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "t:2: line longer than 10 bytes (is this the right input?)");
  }
}

}  // namespace
}  // namespace mapfw
