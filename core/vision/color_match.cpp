#include "core/vision/color_match.hpp"

#include <cmath>

namespace rfgrasp::vision {

using geometry::Vec3;

namespace {
double toLinear(std::uint8_t v) {
  const double c = v / 255.0;
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}
}  // namespace

ColorMatch::ColorMatch(const Vec3& linear_rgb, double tolerance)
    : valid_(linear_rgb.sum() > 0.0),
      chroma_(valid_ ? Vec3(linear_rgb / linear_rgb.sum()) : Vec3::Zero()),
      tolerance_(tolerance) {}

bool ColorMatch::operator()(const hw::RgbdFrame& frame, std::size_t i) const {
  if (!valid_) return false;
  const Vec3 c(toLinear(frame.rgb[3 * i]), toLinear(frame.rgb[3 * i + 1]),
               toLinear(frame.rgb[3 * i + 2]));
  const double sum = c.sum();
  if (sum < 0.05) return false;  // too dark to tell
  return (c / sum - chroma_).norm() < tolerance_;
}

int countColorPixels(const hw::RgbdFrame& frame, const Vec3& linear_rgb, double tolerance) {
  const ColorMatch match(linear_rgb, tolerance);
  int count = 0;
  const std::size_t n = frame.rgb.size() / 3;
  for (std::size_t i = 0; i < n; ++i) count += match(frame, i) ? 1 : 0;
  return count;
}

std::optional<Vec3> colorCentroid(const hw::RgbdFrame& frame, const Vec3& linear_rgb,
                                  double tolerance) {
  const ColorMatch match(linear_rgb, tolerance);
  const auto& K = frame.intrinsics;
  Vec3 sum = Vec3::Zero();
  int count = 0;
  for (int v = 0; v < K.height_px; ++v) {
    for (int u = 0; u < K.width_px; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * K.width_px + u;
      if (i >= frame.depth_m.size() || 3 * i + 2 >= frame.rgb.size()) continue;
      const double d = frame.depth_m[i];
      if (d <= 0.0 || !match(frame, i)) continue;
      sum += frame.T_W_C * Vec3((u - K.cx_px) * d / K.fx_px, (v - K.cy_px) * d / K.fy_px, d);
      ++count;
    }
  }
  if (count == 0) return std::nullopt;
  return Vec3(sum / count);
}

}  // namespace rfgrasp::vision
