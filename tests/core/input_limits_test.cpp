// Hostile maps, plans and scenarios: sizes and numbers a small file can claim.
// Each must be an InputError naming the source, decided before any allocation
// the file's bytes do not justify.
#include <gtest/gtest.h>

#include <climits>
#include <sstream>
#include <string>

#include "allocation_cap.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/grid.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/core/plan.hpp"
#include "mapfw/core/scen_io.hpp"

namespace mapfw {
namespace {

constexpr size_t kMiB = size_t{1} << 20;

// Runs f, which must throw an InputError whose text holds `needle`, asking no more than `cap` bytes at once.
template <class F>
void expect_input_error(F&& f, const std::string& needle, size_t cap = kMiB) {
  test::AllocationCap limit(cap);
  try {
    f();
    ADD_FAILURE() << "accepted; expected an InputError containing '" << needle << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hostile"), std::string::npos) << "must name the source: " << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what() << " (largest allocation asked: " << limit.largest_request()
                  << " bytes)";
  }
  EXPECT_LE(limit.largest_request(), cap);
}

Grid parse_map(const std::string& text) {
  std::istringstream in(text);
  return parse_movingai_map(in, "hostile.map");
}

TEST(MapLimits, HeaderClaimingMoreCellsThanTheFileHoldsAllocatesNothingLarge) {
  // 51 bytes that claim 40000 x 40000 = 1.6e9 cells.
  const std::string text = "type octile\nheight 40000\nwidth 40000\nmap\n........\n";
  expect_input_error([&] { parse_map(text); }, "row");
}

TEST(MapLimits, GridOf2To31CellsIsRefused) {
  // Cell ids are 32-bit: 65536 x 32768 = 2^31 cells cannot be numbered.
  expect_input_error([&] { parse_map("type octile\nheight 65536\nwidth 32768\nmap\n"); }, "cells");
  test::AllocationCap limit(kMiB);
  EXPECT_THROW(Grid::empty(65536, 32768), std::invalid_argument);
  EXPECT_THROW(Grid(46341, 46341, {}), std::invalid_argument);  // 46341^2 wraps a 32-bit int
  EXPECT_LE(limit.largest_request(), kMiB);
}

TEST(MapLimits, LegitimateSmallMapStillParses) {
  // A legitimate small map still parses (the limits are not in the way).
  const Grid g = parse_map("type octile\nheight 2\nwidth 3\nmap\n..@\n...\n");
  EXPECT_EQ(g.size(), 6);
  EXPECT_EQ(g.free_count(), 5);
}

Solution plan(const std::string& text) {
  std::istringstream in(text);
  return parse_plan(Grid::empty(8, 8), in, "hostile.plan");
}

TEST(PlanLimits, CoordinateAboveIntMaxIsAnInputError) {
  // 4294967302 = 2^32 + 6: read as row 6 by a 32-bit cast, it would name a cell inside the map.
  expect_input_error([&] { plan("solution=\n0:(0,4294967302),\n"); }, "4294967302");
  expect_input_error([&] { plan("[[[4294967302,0]]]"); }, "4294967302");
  expect_input_error([&] { plan("[[[0,-4294967290]]]"); }, "-4294967290");
}

TEST(PlanLimits, OversizedNumberIsAnInputErrorNotStol) {
  expect_input_error([&] { plan("solution=\n0:(99999999999999999999999,0),\n"); }, "out of range");
  expect_input_error([&] { plan("solution=\n99999999999999999999999:(0,0),\n"); }, "out of range");
}

TEST(PlanLimits, JsonPathsArePaddedOnlyAsFarAsTheFileJustifies) {
  // 3000 one-step paths and one of 6000 steps: 9000 cells listed, 3001 x 6000 = 18 million after padding.
  std::string text = "[";
  for (int i = 0; i < 3000; ++i) text += "[[0,0]],";
  text += "[";
  for (int t = 0; t < 6000; ++t) text += std::string(t ? "," : "") + (t % 2 ? "[0,1]" : "[0,0]");
  text += "]]";
  expect_input_error([&] { plan(text); }, "pad");
  // Unequal lengths within reason are still padded (agents that arrive early wait at their goal).
  const Solution sol = plan("[[[0,0]],[[1,0],[1,1],[1,2]]]");
  ASSERT_EQ(sol.size(), 3u);
  EXPECT_EQ(sol[2][0], 0);
  EXPECT_EQ(sol[2][1], 10);
}

std::vector<ScenEntry> scen(const std::string& line) {
  std::istringstream in("version 1\n" + line + "\n");
  return parse_scen(in, "hostile.scen");
}

TEST(ScenLimits, CoordinateAboveIntMaxIsAnInputError) {
  expect_input_error([&] { scen("0\tm.map\t8\t8\t4294967302\t0\t1\t1\t2"); }, "4294967302");
  expect_input_error([&] { scen("0\tm.map\t8\t8\t0\t0\t1\t99999999999999999999\t2"); }, "goal y");
  const auto ok = scen("0\tm.map\t8\t8\t2\t3\t1\t1\t2.5");
  ASSERT_EQ(ok.size(), 1u);
  EXPECT_EQ(ok[0].start.row, 3);
  EXPECT_EQ(ok[0].start.col, 2);
}

}  // namespace
}  // namespace mapfw
