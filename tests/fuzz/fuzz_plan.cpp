// Plan files, both formats (parse_plan: LaCAM's `solution=` text, JSON lists of
// [row, col] paths), on a fixed 8x8 map with obstacles; an accepted plan is
// then validated and costed against the instance its first and last steps
// describe, as `mapfw validate` does.
#include <sstream>

#include "fuzz_target.hpp"
#include "mapfw/core/plan.hpp"

namespace {

const mapfw::Grid& grid() {
  static const mapfw::Grid g = [] {
    std::vector<uint8_t> free(64, 1);
    for (int cell : {9, 10, 27, 28, 35, 44, 54}) free[static_cast<size_t>(cell)] = 0;
    return mapfw::Grid(8, 8, free);
  }();
  return g;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mapfw::fuzz::refusals_allowed([&] {
    std::istringstream in{std::string(mapfw::fuzz::text_of(data, size))};
    const mapfw::Solution plan = mapfw::parse_plan(grid(), in, "fuzz.plan");
    if (plan.empty() || plan.front().empty()) return;
    mapfw::Instance inst;
    inst.starts = plan.front();
    inst.goals = plan.back();
    (void)mapfw::validate_solution(grid(), inst, plan);
    (void)mapfw::plan_cost(inst, plan);
  });
  return 0;
}
