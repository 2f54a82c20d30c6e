// The report and an episode animation opened in headless Chromium: the page is
// parsed into the plots and numbers we wrote, the SVG actually paints, and the
// episode page's script drives the animation clock.
#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "mapfw/report/results.hpp"
#include "test_files.hpp"

namespace mapfw::report {
namespace {

const std::string kMapfw = std::string(MAPFW_BINARY_DIR) + "/app/mapfw";
const std::string kShared = MAPFW_SHARED_DIR;

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// One headless Chromium run with a fresh profile; `action` is --dump-dom or --screenshot=FILE.
int chromium(const test::TempDir& dir, const std::string& action, const std::string& page, const std::string& stdout_file) {
  static int profile = 0;
  const std::string cmd = std::string(MAPFW_CHROMIUM) +
                          " --headless --no-sandbox --disable-gpu --disable-background-networking --disable-component-update"
                          " --no-first-run --user-data-dir=" + dir.file("profile" + std::to_string(profile++)) +
                          " --window-size=1200,1600 --virtual-time-budget=2000 " + action + " file://" + page + " > " +
                          stdout_file + " 2> " + dir.file("chromium.log");
  return sh(cmd);
}

struct Rgb {
  int width = 0, height = 0;
  std::vector<unsigned char> pixels;
  // Pixels within `tol` of the colour in every channel.
  size_t count(int r, int g, int b, int tol = 12) const {
    size_t n = 0;
    for (size_t i = 0; i + 2 < pixels.size(); i += 3)
      n += std::abs(pixels[i] - r) <= tol && std::abs(pixels[i + 1] - g) <= tol && std::abs(pixels[i + 2] - b) <= tol;
    return n;
  }
};

Rgb read_png(const std::string& path) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  Rgb out;
  if (!png_image_begin_read_from_file(&image, path.c_str())) return out;
  image.format = PNG_FORMAT_RGB;
  out.pixels.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, out.pixels.data(), 0, nullptr)) return {};
  out.width = static_cast<int>(image.width);
  out.height = static_cast<int>(image.height);
  return out;
}

size_t occurrences(const std::string& text, const std::string& needle) {
  size_t n = 0;
  for (size_t p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
  return n;
}

TEST(BrowserReport, ChromiumShowsThePlotsAndTheNumbersOfTheRun) {
  test::TempDir dir;
  const std::string suite = dir.write("two.yaml",
      "suite: two\nfamilies:\n"
      "  - name: puzzles\n    maps: {generator: puzzles, count: 4}\n    agents: [2, 3]\n    seeds: [0, 1, 2]\n"
      "  - name: random\n    maps: {generator: random, count: 3}\n    agents: [4, 8, 16]\n    horizon: 64\n");
  ASSERT_EQ(sh(kMapfw + " eval --suite " + suite + " --solver greedy --threads 2 --out " + dir.file("r.jsonl") + " > " +
               dir.file("eval.log") + " 2>&1"), 0) << read_file(dir.file("eval.log"));
  ASSERT_EQ(sh(kMapfw + " report --results " + dir.file("r.jsonl") + " --out " + dir.file("rep") + " > " +
               dir.file("report.log") + " 2>&1"), 0) << read_file(dir.file("report.log"));
  const std::string page = dir.file("rep/index.html");
  ASSERT_EQ(chromium(dir, "--dump-dom", page, dir.file("dom.html")), 0) << read_file(dir.file("chromium.log"));
  const std::string dom = read_file(dir.file("dom.html"));
  ASSERT_FALSE(dom.empty()) << read_file(dir.file("chromium.log"));
  EXPECT_EQ(occurrences(dom, "class=\"plot\""), 10u);  // CSR, ISR, SoC, makespan, runtime for each family
  EXPECT_EQ(occurrences(dom, "<polyline class=\"line\""), 10u);
  EXPECT_EQ(occurrences(dom, "class=\"band\""), 10u);
  // Every table row shows the mean CSR of its episodes, computed here from the JSON lines.
  std::map<std::pair<std::string, int>, std::pair<double, int>> csr;
  for (const auto& r : eval::read_results_jsonl(dir.file("r.jsonl"))) {
    auto& [sum, n] = csr[{r.family, r.episode.agents}];
    sum += r.episode.metrics.csr;
    ++n;
  }
  ASSERT_EQ(csr.size(), 5u);
  for (const auto& [key, value] : csr) {
    const size_t section = dom.find("<section class=\"family\" data-family=\"" + key.first + "\"");
    ASSERT_NE(section, std::string::npos) << key.first;
    const size_t row = dom.find("<tr data-solver=\"greedy\" data-agents=\"" + std::to_string(key.second) + "\">", section);
    ASSERT_NE(row, std::string::npos) << key.first << " " << key.second;
    char expected[64];
    std::snprintf(expected, sizeof expected, "<td class=\"csr\">%.3f<span", value.first / value.second);
    EXPECT_EQ(dom.find(expected, row), dom.find("<td class=\"csr\">", row)) << key.first << " " << key.second << ": " << expected;
  }
  // The screenshot has the plots painted: the first series colour (#0072B2) on many pixels.
  ASSERT_EQ(chromium(dir, "--screenshot=" + dir.file("shot.png"), page, dir.file("shot.log")), 0)
      << read_file(dir.file("chromium.log"));
  const Rgb shot = read_png(dir.file("shot.png"));
  ASSERT_EQ(shot.width, 1200);
  ASSERT_EQ(shot.height, 1600);
  EXPECT_GT(shot.count(0x00, 0x72, 0xB2), 500u);
}

TEST(BrowserRender, EpisodePagePaintsTheMapAndItsScriptRunsTheClock) {
  test::TempDir dir;
  const std::string page = dir.file("ep.html");
  ASSERT_EQ(sh(kMapfw + " render --map " + kShared + "/data/maps/movingai/random-32-32-10.map --agents 20 --solver greedy" +
               " --max-steps 48 --out " + page + " > " + dir.file("render.log") + " 2>&1"), 0)
      << read_file(dir.file("render.log"));
  ASSERT_EQ(chromium(dir, "--dump-dom", page, dir.file("dom.html")), 0) << read_file(dir.file("chromium.log"));
  const std::string dom = read_file(dir.file("dom.html"));
  EXPECT_EQ(occurrences(dom, "<circle class=\"agent\""), 20u);
  // The player's label is filled only by the script, from the SVG's animation clock.
  EXPECT_NE(dom.find("<span id=\"label\">step "), std::string::npos) << dom.substr(0, 2000);
  ASSERT_EQ(chromium(dir, "--screenshot=" + dir.file("shot.png"), page, dir.file("shot.log")), 0);
  const Rgb shot = read_png(dir.file("shot.png"));
  ASSERT_GT(shot.width, 0);
  EXPECT_GT(shot.count(0x44, 0x44, 0x44, 4), 1000u);  // obstacles (10% of 32x32 cells, 24 px wide each)
}

}  // namespace
}  // namespace mapfw::report
