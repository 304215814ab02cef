#pragma once
// Attention over heightmaps (paper §V-B): the RF binary mask (a square crop around the RFID's
// location), the RF kernel (a 2-D Gaussian at the RFID's location whose spread is the
// localizer's uncertainty), and the colour attention of the baseline (Yang et al., RA-L 2020:
// the pixels showing the target's colour).

#include <array>
#include <cstdint>
#include <vector>

#include "core/geometry/pose.hpp"
#include "core/vision/color_match.hpp"
#include "core/vision/heightmap.hpp"

namespace rfgrasp::vision {

/// 1 at the pixels whose centre lies in the side_m x side_m square centred at p_W (its x, y),
/// else 0. The paper's square is 11 cm (55 x 55 pixels at 2 mm).
std::vector<std::uint8_t> squareMask(const Heightmaps& maps, const geometry::Vec3& p_W,
                                     double side_m = 0.11);

/// The RF kernel: exp(-d^T S^-1 d / 2) at each pixel centre, d = (x, y) - p_W's (x, y), peak 1.
/// S is the x-y block of Sigma_p with each eigenvalue raised to at least sigma_floor_m^2, so a
/// confident localizer still leaves the network a few centimetres to choose from, and a
/// degenerate covariance never divides by zero.
std::vector<float> gaussianKernel(const Heightmaps& maps, const geometry::Vec3& p_W,
                                  const geometry::Mat3& Sigma_p, double sigma_floor_m = 0.01);

struct ColorAttentionOptions {
  ColorMatchOptions match;      ///< what the target's colour is (color_match.hpp)
  double min_height_m = 0.003;  ///< pixels on the bare table never count
  int min_pixels = 100;         ///< the baseline's "more than 100 pixels" (§VI)
  double sigma_floor_m = 0.01;
};

struct ColorAttention {
  std::vector<std::uint8_t> mask;  ///< 1 where the pixel matches the target colour
  int count = 0;
  bool found = false;                                  ///< count >= min_pixels
  geometry::Vec3 centroid_W = geometry::Vec3::Zero();  ///< mean pixel centre (z = table)
  geometry::Mat3 Sigma = geometry::Mat3::Identity();   ///< spread of the pixels (x-y block)
};

/// The pixels that show `target_linear_rgb` (see the options).
ColorAttention colorAttention(const Heightmaps& maps, const geometry::Vec3& target_linear_rgb,
                              const ColorAttentionOptions& options = {});

}  // namespace rfgrasp::vision
