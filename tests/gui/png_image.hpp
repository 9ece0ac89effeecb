// Test support: reads an 8-bit RGB or RGBA PNG (what sumo-gui's screenshots are) into RGB pixels.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace lc::test {

// An image as rows of RGB bytes.
struct RgbImage {
  int width = 0;              // pixels
  int height = 0;             // pixels
  std::vector<std::uint8_t> rgb;  // width * height * 3 bytes, row after row from the top
  // Red, green, blue of pixel (x, y).
  const std::uint8_t* at(int x, int y) const { return &rgb[(static_cast<std::size_t>(y) * width + x) * 3]; }
};

// Decodes a PNG file (8-bit, RGB or RGBA, not interlaced); throws std::runtime_error saying what it cannot read.
RgbImage read_png(const std::string& path);

}  // namespace lc::test
