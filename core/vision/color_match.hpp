#pragma once
// What "the target's colour" means, in one place, for the colour-attention baselines: the
// attention mask of their grasp policy (attention.hpp), the pixel count of their planner's stop
// test and the centroid their grasp view looks at (the engine) all ask ColorMatch.
//
// A pixel matches when its chromaticity (r, g, b) / (r + g + b), of the camera's 8-bit values,
// lies within max_chroma_distance of the target's, its colour encoded as the camera encodes it
// (gamma 2.2, as the simulator's renderer writes and a D415's colour stream about does), and it
// is bright enough to tell (r + g + b at least min_brightness). Chromaticity ignores brightness,
// which lighting and shading change; the baselines still suffer from colour casts, as in the
// paper.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "core/geometry/pose.hpp"
#include "core/hw/types.hpp"

namespace rfgrasp::vision {

struct ColorMatchOptions {
  double max_chroma_distance = 0.08;
  int min_brightness = 40;  ///< r + g + b of a pixel, 8-bit, to be judged at all
};

/// Converts a linear-RGB colour in [0, 1] to the 8-bit, gamma-2.2-encoded values a camera
/// (and the simulator's renderer) writes.
std::array<std::uint8_t, 3> encodeLinearRgb(const geometry::Vec3& linear_rgb);

class ColorMatch {
 public:
  explicit ColorMatch(const geometry::Vec3& target_linear_rgb, ColorMatchOptions options = {});
  /// Whether a pixel of these 8-bit values shows the target's colour.
  [[nodiscard]] bool operator()(std::uint8_t r, std::uint8_t g, std::uint8_t b) const;

 private:
  geometry::Vec3 chroma_;
  ColorMatchOptions options_;
};

/// Camera pixels (in one frame) that show the target's colour.
int countColorPixels(const hw::RgbdFrame& frame, const geometry::Vec3& linear_rgb,
                     const ColorMatchOptions& options = {});

/// Where those pixels lie in the world: the mean of their back-projected depths (pixels without
/// depth left out); empty when none has depth.
std::optional<geometry::Vec3> colorCentroid(const hw::RgbdFrame& frame,
                                            const geometry::Vec3& linear_rgb,
                                            const ColorMatchOptions& options = {});

/// Pixels of the target's colour that show something inside `box_B` (a box in the frame
/// T_W_B): with depth, where the back-projected point lies in the box; without depth, where the
/// pixel's ray meets the box nearer than the camera measures (a surface too close to range: what
/// the gripper holds, right under the wrist camera). What a pixel shows beyond the box (the table
/// under what is held) does not count.
int countColorPixelsIn(const hw::RgbdFrame& frame, const geometry::Vec3& linear_rgb,
                       const geometry::Pose& T_W_B, const geometry::Aabb& box_B,
                       const ColorMatchOptions& options = {});

}  // namespace rfgrasp::vision
