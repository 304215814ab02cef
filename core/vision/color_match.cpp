#include "core/vision/color_match.hpp"

#include <algorithm>
#include <cmath>

namespace rfgrasp::vision {

using geometry::Vec3;

namespace {
Vec3 chroma(double r, double g, double b) {
  const double s = r + g + b;
  return s > 0 ? Vec3(r / s, g / s, b / s) : Vec3::Constant(1.0 / 3);
}
// Whether the segment o + t d, t in [0, t_max], meets the box (slabs).
bool segmentMeets(const Vec3& o, const Vec3& d, double t_max, const geometry::Aabb& box) {
  double lo = 0.0, hi = t_max;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-12) {
      if (o[k] < box.min[k] || o[k] > box.max[k]) return false;
      continue;
    }
    double t0 = (box.min[k] - o[k]) / d[k];
    double t1 = (box.max[k] - o[k]) / d[k];
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
    if (lo > hi) return false;
  }
  return true;
}
}  // namespace

std::array<std::uint8_t, 3> encodeLinearRgb(const Vec3& linear_rgb) {
  std::array<std::uint8_t, 3> out{};
  for (int k = 0; k < 3; ++k) {
    const double v = std::clamp(linear_rgb[k], 0.0, 1.0);
    out[k] = static_cast<std::uint8_t>(std::lround(255.0 * std::pow(v, 1.0 / 2.2)));
  }
  return out;
}

ColorMatch::ColorMatch(const Vec3& target_linear_rgb, ColorMatchOptions options)
    : options_(options) {
  const auto enc = encodeLinearRgb(target_linear_rgb);
  chroma_ = chroma(enc[0], enc[1], enc[2]);
}

bool ColorMatch::operator()(std::uint8_t r, std::uint8_t g, std::uint8_t b) const {
  if (r + g + b < options_.min_brightness) return false;
  return (chroma(r, g, b) - chroma_).norm() <= options_.max_chroma_distance;
}

int countColorPixels(const hw::RgbdFrame& frame, const Vec3& linear_rgb,
                     const ColorMatchOptions& options) {
  const ColorMatch match(linear_rgb, options);
  int count = 0;
  const std::size_t n = frame.rgb.size() / 3;
  for (std::size_t i = 0; i < n; ++i) {
    count += match(frame.rgb[3 * i], frame.rgb[3 * i + 1], frame.rgb[3 * i + 2]) ? 1 : 0;
  }
  return count;
}

std::optional<Vec3> colorCentroid(const hw::RgbdFrame& frame, const Vec3& linear_rgb,
                                  const ColorMatchOptions& options) {
  const ColorMatch match(linear_rgb, options);
  const auto& K = frame.intrinsics;
  Vec3 sum = Vec3::Zero();
  int count = 0;
  for (int v = 0; v < K.height_px; ++v) {
    for (int u = 0; u < K.width_px; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * K.width_px + u;
      if (i >= frame.depth_m.size() || 3 * i + 2 >= frame.rgb.size()) continue;
      const double d = frame.depth_m[i];
      if (d <= 0.0 || !match(frame.rgb[3 * i], frame.rgb[3 * i + 1], frame.rgb[3 * i + 2])) {
        continue;
      }
      sum += frame.T_W_C * Vec3((u - K.cx_px) * d / K.fx_px, (v - K.cy_px) * d / K.fy_px, d);
      ++count;
    }
  }
  if (count == 0) return std::nullopt;
  return Vec3(sum / count);
}

int countColorPixelsIn(const hw::RgbdFrame& frame, const Vec3& linear_rgb,
                       const geometry::Pose& T_W_B, const geometry::Aabb& box_B,
                       const ColorMatchOptions& options) {
  const ColorMatch match(linear_rgb, options);
  const auto& K = frame.intrinsics;
  const geometry::Pose T_B_C = T_W_B.inverse() * frame.T_W_C;
  const Vec3 o_B = T_B_C.translation();
  int count = 0;
  for (int v = 0; v < K.height_px; ++v) {
    for (int u = 0; u < K.width_px; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * K.width_px + u;
      if (i >= frame.depth_m.size() || 3 * i + 2 >= frame.rgb.size()) continue;
      if (!match(frame.rgb[3 * i], frame.rgb[3 * i + 1], frame.rgb[3 * i + 2])) continue;
      // The ray through the pixel, at unit depth (z forward in the optical frame).
      const Vec3 ray_B = T_B_C.linear() * Vec3((u - K.cx_px) / K.fx_px, (v - K.cy_px) / K.fy_px, 1);
      const double d = frame.depth_m[i];
      const bool inside = d > 0.0 ? box_B.contains(o_B + d * ray_B)
                                  : segmentMeets(o_B, ray_B, K.depth_min_m, box_B);
      count += inside ? 1 : 0;
    }
  }
  return count;
}

}  // namespace rfgrasp::vision
