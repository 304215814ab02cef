#pragma once
// Orthographic colour and depth heightmaps of the workspace, projected onto the table plane
// (paper §V; VPG: 2 mm per pixel). Row r, column c covers the square whose corner nearest to
// origin_W is origin_W + (c * resolution_m, r * resolution_m): columns run along +x, rows along
// +y of the world.

#include <cstdint>
#include <vector>

#include "core/geometry/pose.hpp"

namespace rfgrasp::vision {

struct Heightmaps {
  geometry::Vec3 origin_W = geometry::Vec3::Zero();  ///< corner of pixel (0, 0); z = table top
  double resolution_m = 0.002;
  int width_px = 0;                 ///< along +x
  int height_px = 0;                ///< along +y
  std::vector<float> height_m;      ///< height above the table per pixel (>= 0)
  std::vector<std::uint8_t> rgb;    ///< 3 bytes per pixel
  std::vector<std::uint8_t> known;  ///< 1 where a point fell in the cell, 0 where it was filled

  [[nodiscard]] bool empty() const { return width_px == 0 || height_px == 0; }
  [[nodiscard]] std::size_t index(int row, int col) const {
    return static_cast<std::size_t>(row) * width_px + col;
  }
  /// World x, y of a pixel's centre.
  [[nodiscard]] geometry::Vec3 pixelCenter_W(int row, int col) const {
    return origin_W + geometry::Vec3((col + 0.5) * resolution_m, (row + 0.5) * resolution_m, 0.0);
  }
};

}  // namespace rfgrasp::vision
