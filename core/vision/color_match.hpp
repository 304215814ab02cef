#pragma once
// What "the target's colour" means, in one place: the colour-attention baselines' planner stop
// test counts the pixels of a frame that match it, their grasp view looks at where they lie.

#include <cstddef>
#include <optional>

#include "core/geometry/pose.hpp"
#include "core/hw/types.hpp"

namespace rfgrasp::vision {

/// Whether pixels have the colour `linear_rgb` within `tolerance`. Compared in normalised
/// chromaticity plus brightness, so that lighting changes of intensity matter less than hue
/// (the baseline still suffers from colour casts, as in the paper).
class ColorMatch {
 public:
  ColorMatch(const geometry::Vec3& linear_rgb, double tolerance);
  /// Pixel i of `frame` (row-major, 3 bytes each).
  bool operator()(const hw::RgbdFrame& frame, std::size_t i) const;

 private:
  bool valid_;
  geometry::Vec3 chroma_;
  double tolerance_;
};

/// Camera pixels (in one frame) whose colour is within tolerance of `linear_rgb`.
int countColorPixels(const hw::RgbdFrame& frame, const geometry::Vec3& linear_rgb,
                     double tolerance);

/// Where those pixels lie in the world: the mean of their back-projected depths (pixels without
/// depth left out); empty when none has depth.
std::optional<geometry::Vec3> colorCentroid(const hw::RgbdFrame& frame,
                                            const geometry::Vec3& linear_rgb, double tolerance);

}  // namespace rfgrasp::vision
