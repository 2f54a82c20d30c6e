// Suite YAML, both formats (parse_suite): our `families:` files and
// pogema-toolbox evaluation configs (`environment:` with grid_search lists).
// Built twice, as fuzz_suite and fuzz_pogema_config, each with its own seeds.
#include <filesystem>

#include "fuzz_target.hpp"
#include "mapfw/eval/suite.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // The suite's folder: a sibling maps.yaml of three small maps that
  // pogema-toolbox configs can name (other files a suite names are missing:
  // MissingInput, an InputError).
  static const std::string base = [] {
    const auto dir = std::filesystem::path(mapfw::fuzz::as_file("", ".unused")).parent_path() / "suite-base";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "maps.yaml") << "maze-00: |-\n  ....\n  .##.\n  ....\nmaze-01: |-\n  .....\n  .#.#.\n  .....\n"
                                        "open: |-\n  ......\n  ......\n";
    return dir.string();
  }();
  // A suite may legitimately hold 2^24 cells of maps (~400 MB as Grids): more than the
  // fuzzer's 512 MB under ASan once its quarantine holds the last input's. The budget is
  // the same code path at a size the fuzzer can afford (1 MB of cells, ~25 MB).
  static const mapfw::eval::SuiteOptions options = [] {
    mapfw::eval::SuiteOptions o;
    o.max_cells = int64_t{1} << 20;
    return o;
  }();
  mapfw::fuzz::refusals_allowed([&] {
    (void)mapfw::eval::parse_suite(std::string(mapfw::fuzz::text_of(data, size)), "fuzz-suite.yaml", base, options);
  });
  return 0;
}
