#pragma once
// Image-source reflection off a flat surface, shared by the RF channel simulator and the
// localizer's multipath model.

#include <cmath>
#include <optional>

#include "core/geometry/pose.hpp"

namespace rfgrasp::geometry {

/// The specular path a -> S -> b off the plane through `point` with normal `normal`.
struct SpecularPath {
  Vec3 S = Vec3::Zero();  ///< where the path meets the plane
  double length_m = 0.0;  ///< |a - S| + |S - b|
};

/// Empty when a and b are not both strictly in front of the plane (the side `normal` points
/// to) or the path is degenerate; `bounds` (when valid) limits where S may lie.
inline std::optional<SpecularPath> specularPath(const Vec3& a, const Vec3& b, const Vec3& point,
                                                const Vec3& normal, const Aabb& bounds) {
  const Vec3 n = normal.normalized();
  const double sa = n.dot(a - point);
  const double sb = n.dot(b - point);
  if (sa <= 0.0 || sb <= 0.0) return std::nullopt;
  const Vec3 image = a - 2.0 * sa * n;  // a mirrored through the plane
  const Vec3 to_b = b - image;
  const double denom = n.dot(to_b);
  if (std::abs(denom) < 1e-12) return std::nullopt;
  const Vec3 S = image + (n.dot(point - image) / denom) * to_b;
  if (bounds.valid() && !bounds.contains(S)) return std::nullopt;
  return SpecularPath{S, to_b.norm()};
}

}  // namespace rfgrasp::geometry
