#pragma once
// Test helper: a synthetic scene with exact answers for the heightmap tests, ray cast from a
// pinhole camera looking straight down.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>

#include "core/hw/types.hpp"

namespace rfgrasp::vision::testing {

using geometry::Vec3;

// The table plane z = 0 (grey) and one axis-aligned box (red) resting on it.
struct BoxScene {
  Vec3 min{0.60, 0.00, 0.0};
  Vec3 max{0.66, 0.04, 0.05};
};

inline std::optional<double> rayBox(const Vec3& o, const Vec3& d, const Vec3& lo, const Vec3& hi) {
  double t0 = 0.0, t1 = 1e9;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (o[k] < lo[k] || o[k] > hi[k]) return std::nullopt;
      continue;
    }
    double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  if (t0 > t1) return std::nullopt;
  return t0;
}

// Camera at `eye` looking down -z, image x along +x of the world, image y along -y.
inline hw::RgbdFrame renderTopDown(const BoxScene& s, const Vec3& eye, int w = 640, int h = 480,
                                   double f = 900.0) {
  hw::RgbdFrame fr;
  fr.intrinsics.width_px = w;
  fr.intrinsics.height_px = h;
  fr.intrinsics.fx_px = fr.intrinsics.fy_px = f;
  fr.intrinsics.cx_px = 0.5 * (w - 1);
  fr.intrinsics.cy_px = 0.5 * (h - 1);
  fr.T_W_C = geometry::Pose::Identity();
  geometry::Mat3 R;
  R.col(0) = Vec3::UnitX();
  R.col(1) = -Vec3::UnitY();
  R.col(2) = -Vec3::UnitZ();
  fr.T_W_C.linear() = R;
  fr.T_W_C.translation() = eye;
  fr.depth_m.assign(static_cast<std::size_t>(w) * h, 0.0f);
  fr.rgb.assign(3 * static_cast<std::size_t>(w) * h, 0);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Vec3 d_C((u - fr.intrinsics.cx_px) / f, (v - fr.intrinsics.cy_px) / f, 1.0);
      const Vec3 d_W = R * d_C;  // z-depth = t since d_C.z = 1
      double t = eye.z() / -d_W.z();
      std::array<std::uint8_t, 3> col{120, 120, 120};
      if (auto tb = rayBox(eye, d_W, s.min, s.max); tb && *tb < t) {
        t = *tb;
        col = {200, 30, 30};
      }
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      fr.depth_m[i] = static_cast<float>(t);
      for (int k = 0; k < 3; ++k) fr.rgb[3 * i + k] = col[k];
    }
  }
  return fr;
}

}  // namespace rfgrasp::vision::testing
