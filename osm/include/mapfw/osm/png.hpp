#pragma once
// Grey-scale PNG output (libpng) for previews, with text chunks such as the
// ODbL attribution that every output of the generator carries.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace mapfw::osm {

struct GreyImage {
  int width = 0, height = 0;
  std::vector<uint8_t> pixels;  // row-major, 0 black .. 255 white
  GreyImage() = default;
  GreyImage(int w, int h, uint8_t fill) : width(w), height(h), pixels(static_cast<size_t>(w) * h, fill) {}
  uint8_t& at(int x, int y) { return pixels[static_cast<size_t>(y) * width + x]; }
};

// Throws std::runtime_error naming the path when it cannot be written.
void write_png(const GreyImage& image, const std::string& path,
               const std::vector<std::pair<std::string, std::string>>& text = {});

}  // namespace mapfw::osm
