#include "core/mapping/testing/synthetic_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace rfgrasp::mapping::testing {

using geometry::Vec3;

namespace {

// Slab test: entry range of the ray into the box, if it hits it at t >= 0.
std::optional<double> rayBox(const Vec3& o, const Vec3& d, const geometry::Aabb& b) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-15) {
      if (o[i] < b.min[i] || o[i] > b.max[i]) return std::nullopt;
      continue;
    }
    double ta = (b.min[i] - o[i]) / d[i], tb = (b.max[i] - o[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return std::nullopt;
  }
  return t0;
}

}  // namespace

std::optional<double> SyntheticScene::raycast(const Vec3& o, const Vec3& d) const {
  std::optional<double> best;
  if (std::abs(d.z()) > 1e-15) {
    const double t = (table_height_m - o.z()) / d.z();
    if (t >= 0.0) {
      const Vec3 p = o + t * d;
      if (p.x() >= table_area_W.min.x() && p.x() <= table_area_W.max.x() &&
          p.y() >= table_area_W.min.y() && p.y() <= table_area_W.max.y())
        best = t;
    }
  }
  for (const auto& b : boxes)
    if (auto t = rayBox(o, d, b); t && (!best || *t < *best)) best = t;
  return best;
}

bool SyntheticScene::insideSolid(const Vec3& p) const {
  if (p.z() < table_height_m) return true;
  return std::any_of(boxes.begin(), boxes.end(), [&](const auto& b) { return b.contains(p); });
}

bool SyntheticScene::voxelTouchesSurface(const Vec3& c, double h) const {
  const Vec3 lo = c - Vec3::Constant(0.5 * h), hi = c + Vec3::Constant(0.5 * h);
  if (lo.z() <= table_height_m && hi.z() >= table_height_m && hi.x() >= table_area_W.min.x() &&
      lo.x() <= table_area_W.max.x() && hi.y() >= table_area_W.min.y() &&
      lo.y() <= table_area_W.max.y())
    return true;
  for (const auto& b : boxes) {
    const bool overlaps =
        (hi.array() >= b.min.array()).all() && (lo.array() <= b.max.array()).all();
    const bool inside = (lo.array() > b.min.array()).all() && (hi.array() < b.max.array()).all();
    if (overlaps && !inside) return true;
  }
  return false;
}

bool SyntheticScene::visibleFrom(const Vec3& eye, const Vec3& p) const {
  const Vec3 d = p - eye;
  const double r = d.norm();
  if (r < 1e-12) return true;
  const auto t = raycast(eye, d / r);
  return !t || *t >= r - 1e-9;
}

hw::RgbdFrame renderDepth(const SyntheticScene& scene, const hw::CameraIntrinsics& in,
                          const geometry::Pose& T_W_C, double noise_sigma_m, std::uint64_t seed) {
  hw::RgbdFrame frame;
  frame.intrinsics = in;
  frame.T_W_C = T_W_C;
  frame.depth_m.assign(static_cast<std::size_t>(in.width_px) * in.height_px, 0.0f);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const Vec3 o = T_W_C.translation();
  const geometry::Mat3 R = T_W_C.linear();
  for (int v = 0; v < in.height_px; ++v)
    for (int u = 0; u < in.width_px; ++u) {
      const Vec3 ray_C((u - in.cx_px) / in.fx_px, (v - in.cy_px) / in.fy_px, 1.0);
      const double scale = ray_C.norm();
      const auto t = scene.raycast(o, R * ray_C / scale);
      if (!t) continue;
      double z = *t / scale;
      if (noise_sigma_m > 0.0) z += noise(rng) * noise_sigma_m * (z / 0.7) * (z / 0.7);
      if (z < in.depth_min_m || z > in.depth_max_m) continue;
      frame.depth_m[static_cast<std::size_t>(v) * in.width_px + u] = static_cast<float>(z);
    }
  return frame;
}

geometry::Pose lookAt(const Vec3& eye, const Vec3& target, const Vec3& up_W) {
  const Vec3 z = (target - eye).normalized();
  Vec3 down = -up_W;
  down -= down.dot(z) * z;
  if (down.norm() < 1e-9) {  // looking along up: any perpendicular will do
    down = z.unitOrthogonal();
  }
  const Vec3 y = down.normalized();
  const Vec3 x = y.cross(z);
  geometry::Pose T = geometry::Pose::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

TruthClass truthInView(const SyntheticScene& scene, const hw::CameraIntrinsics& in,
                       const geometry::Pose& T_W_C, double max_range_m, const Vec3& c, double h) {
  const Vec3 p_C = T_W_C.inverse(Eigen::Isometry) * c;
  if (p_C.z() <= in.depth_min_m) return TruthClass::kOutsideView;
  const double u = in.fx_px * p_C.x() / p_C.z() + in.cx_px;
  const double v = in.fy_px * p_C.y() / p_C.z() + in.cy_px;
  if (u < -0.5 || v < -0.5 || u > in.width_px - 0.5 || v > in.height_px - 0.5)
    return TruthClass::kOutsideView;
  const Vec3 eye = T_W_C.translation();
  const double r = (c - eye).norm();
  if (r > max_range_m) return TruthClass::kOutsideView;
  const Vec3 dir = (c - eye) / r;
  const double half_diag = 0.5 * std::sqrt(3.0) * h;
  const auto hit = scene.raycast(eye, dir);
  // The pixel measures nothing (depth 0) when its ray misses everything or ends beyond the
  // camera's depth range; T_W_C's z axis gives the ray's z-depth.
  if (!hit) return TruthClass::kOutsideView;
  const double hit_depth = *hit * dir.dot(T_W_C.linear().col(2));
  if (hit_depth > in.depth_max_m || hit_depth < in.depth_min_m) return TruthClass::kOutsideView;
  const double r_hit = *hit;
  const bool touches = scene.voxelTouchesSurface(c, h);
  if (r_hit > max_range_m) {  // a max-range pixel: free space up to the limit
    return r + half_diag < max_range_m && !touches ? TruthClass::kFree : TruthClass::kAmbiguous;
  }
  if (r + half_diag < r_hit) return touches ? TruthClass::kAmbiguous : TruthClass::kFree;
  const Vec3 q = eye + r_hit * dir;
  if (((q - c).cwiseAbs().array() <= 0.5 * h).all()) return TruthClass::kOccupied;
  if (r - half_diag > r_hit) {
    for (int corner = 0; corner < 8; ++corner) {
      const Vec3 p =
          c + 0.5 * h * Vec3(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
      if (scene.visibleFrom(eye, p)) return TruthClass::kAmbiguous;
    }
    return TruthClass::kOccluded;
  }
  return TruthClass::kAmbiguous;
}

double distanceToBox(const Vec3& p, const geometry::Aabb& box) {
  const Vec3 outside = (box.min - p).cwiseMax(p - box.max).cwiseMax(0.0);
  return outside.norm();
}

}  // namespace rfgrasp::mapping::testing
