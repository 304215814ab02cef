#pragma once
// What the renderer's tests build their views and scenes from: a camera straight down and a
// box primitive.

#include "sim/render/renderer.hpp"

namespace rfgrasp::sim::testing {

// A camera at (x, y, h) looking straight down; image right = -y_W, image down = -x_W.
inline Pose downwardCamera(double x, double y, double h) {
  Pose T = Pose::Identity();
  T.linear().col(0) = -Vec3::UnitY();
  T.linear().col(1) = -Vec3::UnitX();
  T.linear().col(2) = -Vec3::UnitZ();
  T.translation() = Vec3(x, y, h);
  return T;
}

inline RenderPrimitive box(const Vec3& size, const Vec3& center, std::int32_t label,
                           Rgb color = {0.8, 0.2, 0.2}) {
  RenderPrimitive p;
  p.shape = Box{size};
  p.T_W_P.translation() = center;
  p.color = color;
  p.label = label;
  return p;
}

}  // namespace rfgrasp::sim::testing
