#pragma once
// Canned planning problems for planner tests and self-tests: an analytic world of axis-aligned
// boxes on a table, exact clearance and occlusion queries over it, and WorldSnapshot assembly
// for a robot model and joint state. Header-only, Eigen and the SDK only (no GoogleTest), so a
// plugin's selfTest() can build its canned problem from it too.
//
// Exact by construction: distance to a union of boxes is the minimum of the distances to each
// box, and the first hit of a ray is the nearest slab-test entry, so tests can check planners
// against answers computed independently through core/belief.

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "core/belief/observation_model.hpp"
#include "core/belief/world_snapshot.hpp"
#include "core/geometry/joints.hpp"
#include "core/robot/robot_model.hpp"

namespace rfgrasp::plugin::testing {

/// The cell's home joint state: the camera about 0.5 m above the table, looking down.
inline JointVector homeJointState() {
  JointVector q;
  q << 3.14159, -1.2, 1.0, -1.37, -1.57, 0.0;
  return q;
}

/// Solids: the table slab (top at table_height_m) and boxes standing on it.
struct BoxWorld {
  double table_height_m = 0.0;
  geometry::Aabb table_W{{-0.2, -0.9, -0.05}, {1.4, 0.9, 0.0}};
  std::vector<geometry::Aabb> boxes;

  [[nodiscard]] std::vector<geometry::Aabb> solids() const {
    std::vector<geometry::Aabb> all = boxes;
    geometry::Aabb table = table_W;
    table.max.z() = table_height_m;
    table.min.z() = std::min(table.min.z(), table_height_m - 0.05);
    all.push_back(table);
    return all;
  }
};

/// Distance from p to the box (0 inside) and its gradient (zero inside).
inline double boxDistance(const geometry::Aabb& box, const geometry::Vec3& p,
                          geometry::Vec3* gradient = nullptr) {
  const geometry::Vec3 closest = p.cwiseMax(box.min).cwiseMin(box.max);
  const geometry::Vec3 d = p - closest;
  const double dist = d.norm();
  if (gradient != nullptr)
    *gradient = dist > 0.0 ? geometry::Vec3(d / dist) : geometry::Vec3::Zero();
  return dist;
}

/// Entry range of the ray o + t·dir (unit dir) into the box, 0 when o is inside, or +inf.
inline double boxEntryRange(const geometry::Aabb& box, const geometry::Vec3& o,
                            const geometry::Vec3& dir) {
  double t_near = 0.0;
  double t_far = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(dir[i]) < 1e-15) {
      if (o[i] < box.min[i] || o[i] > box.max[i]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double t0 = (box.min[i] - o[i]) / dir[i];
    double t1 = (box.max[i] - o[i]) / dir[i];
    if (t0 > t1) std::swap(t0, t1);
    t_near = std::max(t_near, t0);
    t_far = std::min(t_far, t1);
    if (t_near > t_far) return std::numeric_limits<double>::infinity();
  }
  return t_near;
}

/// ClearanceQuery over a BoxWorld: exact distance to the nearest solid, clamped.
class BoxClearance final : public belief::ClearanceQuery {
 public:
  explicit BoxClearance(const BoxWorld& world, double max_distance_m = 0.5)
      : solids_(world.solids()), max_distance_m_(max_distance_m) {}
  [[nodiscard]] double distance(const geometry::Vec3& p_W,
                                geometry::Vec3* gradient_W) const override {
    double best = max_distance_m_;
    geometry::Vec3 best_gradient = geometry::Vec3::Zero();
    for (const auto& box : solids_) {
      geometry::Vec3 g;
      const double d = boxDistance(box, p_W, &g);
      if (d < best) {
        best = d;
        best_gradient = g;
      }
    }
    if (gradient_W != nullptr) *gradient_W = best_gradient;
    return best;
  }
  [[nodiscard]] double maxDistance() const override { return max_distance_m_; }

 private:
  std::vector<geometry::Aabb> solids_;
  double max_distance_m_;
};

/// OcclusionQuery over a BoxWorld: the nearest slab-test entry along the ray.
class BoxOcclusion final : public belief::OcclusionQuery {
 public:
  explicit BoxOcclusion(const BoxWorld& world) : solids_(world.solids()) {}
  [[nodiscard]] double firstOccupiedRange(const geometry::Vec3& origin_W,
                                          const geometry::Vec3& direction_W,
                                          double max_range_m) const override {
    double best = kNoHit;
    for (const auto& box : solids_)
      best = std::min(best, boxEntryRange(box, origin_W, direction_W));
    return best <= max_range_m ? best : kNoHit;
  }

 private:
  std::vector<geometry::Aabb> solids_;
};

/// A Gaussian region with a diagonal covariance of the given standard deviations.
inline belief::GaussianRegion makeRegion(const geometry::Vec3& mean_W,
                                         const geometry::Vec3& sigma_m, int voxel_count,
                                         bool contains_tag = false) {
  belief::GaussianRegion r;
  r.mean_W = mean_W;
  r.Sigma = sigma_m.cwiseProduct(sigma_m).asDiagonal();
  r.voxel_count = voxel_count;
  r.volume_m3 = voxel_count * 1e-6;
  r.contains_tag = contains_tag;
  r.source = belief::RegionSource::kCluster;
  return r;
}

/// The frustum a snapshot implies (its intrinsics, far plane capped at camera_far_m).
inline belief::Frustum snapshotFrustum(const belief::WorldSnapshot& s) {
  auto f = belief::Frustum::fromIntrinsics(s.intrinsics, s.camera_far_m);
  RFGRASP_CHECK(f.has_value(), "canned snapshots have valid intrinsics");
  return *f;
}

/// Fraction of the voxel centres of the box `extent_m` around p (voxel side h) that a camera at
/// T_W_C sees in one view: inside the frustum and not behind the first solid on the ray.
inline double visibleFraction(const BoxWorld& world, const belief::Frustum& frustum,
                              const geometry::Pose& T_W_C, const geometry::Vec3& p_W,
                              const geometry::Vec3& extent_m, double h) {
  const BoxOcclusion occlusion(world);
  const geometry::Vec3 o = T_W_C.translation();
  int seen = 0, total = 0;
  const int nx = std::max(1, static_cast<int>(std::lround(extent_m.x() / h)));
  const int ny = std::max(1, static_cast<int>(std::lround(extent_m.y() / h)));
  const int nz = std::max(1, static_cast<int>(std::lround(extent_m.z() / h)));
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        const geometry::Vec3 c =
            p_W - 0.5 * extent_m + geometry::Vec3((i + 0.5) * h, (j + 0.5) * h, (k + 0.5) * h);
        ++total;
        const geometry::Vec3 c_C = belief::toCamera(T_W_C, c);
        if (belief::frustumSignedDistance<double>(frustum, c_C) >= 0.0) continue;
        const double range = (c - o).norm();
        const double hit = occlusion.firstOccupiedRange(o, (c - o) / range, frustum.far_m);
        // A voxel is seen when the ray reaches it (free) or ends on its surface (occupied).
        if (hit >= range - 0.5 * std::sqrt(3.0) * h) ++seen;
      }
  return total > 0 ? static_cast<double>(seen) / total : 0.0;
}

/// A snapshot of `world` for the arm at q. With a tag at tag_p_W, regions[0] must be the tag's
/// region (contains_tag is set on it) and the visible fraction of paper Eq. 2 is computed for
/// the current view.
inline belief::WorldSnapshot makeSnapshot(const robot::RobotModel& robot, const JointVector& q,
                                          const BoxWorld& world,
                                          std::vector<belief::GaussianRegion> regions,
                                          std::optional<geometry::Vec3> tag_p_W = std::nullopt,
                                          double tag_sigma_m = 0.02) {
  belief::WorldSnapshot s;
  s.q = q;
  s.T_W_C = robot.cameraPose(q);
  s.table_height_m = world.table_height_m;
  s.clearance = std::make_shared<BoxClearance>(world);
  s.occlusion = std::make_shared<BoxOcclusion>(world);
  if (tag_p_W) {
    s.tag.seen = true;
    s.tag.p_W = *tag_p_W;
    s.tag.Sigma_p = geometry::Mat3::Identity() * tag_sigma_m * tag_sigma_m;
    if (!regions.empty()) regions.front().contains_tag = true;
  }
  s.regions = std::move(regions);
  if (tag_p_W)
    s.tag_visible_fraction = visibleFraction(world, snapshotFrustum(s), s.T_W_C, *tag_p_W,
                                             geometry::Vec3(0.05, 0.05, 0.10), s.voxel_size_m);
  return s;
}

/// The regions after observing them from each waypoint's camera pose in turn (core/belief's
/// EKF), for checking a planned trajectory independently of the planner.
inline std::vector<belief::GaussianRegion> propagateAlong(
    const robot::RobotModel& robot, const belief::WorldSnapshot& s,
    std::span<const JointVector> waypoints, const belief::ObservationModel& model = {}) {
  std::vector<belief::GaussianRegion> regions = s.regions;
  const belief::Frustum frustum = snapshotFrustum(s);
  for (const JointVector& q : waypoints)
    regions =
        belief::observeRegions(regions, robot.cameraPose(q), frustum, model, s.occlusion.get());
  return regions;
}

/// A tag 2 cm above the table, hidden from the home camera by a tall box between them; a
/// second, larger occluded region behind another box on the other side. regions[0] is the
/// tag's region (a cluster), regions[1] the larger one.
struct OccludedTagScene {
  BoxWorld world;
  geometry::Vec3 tag_p_W;
  std::vector<belief::GaussianRegion> regions;
};

inline OccludedTagScene occludedTagScene(const robot::RobotModel& robot) {
  // Boxes are placed relative to the home camera so that the scene stays valid for a
  // calibrated hand-eye transform too.
  const geometry::Vec3 eye = robot.cameraPose(homeJointState()).translation();
  OccludedTagScene scene;
  const double cx = eye.x();
  const double cy = eye.y();
  // Tag at +0.22 m in y from the point below the camera; the wall at +0.06..+0.14 m, 0.32 m
  // tall, crosses every ray from the camera to the tag's neighbourhood.
  scene.tag_p_W = geometry::Vec3(cx, cy + 0.22, 0.02);
  scene.world.boxes.push_back({{cx - 0.12, cy + 0.06, 0.0}, {cx + 0.12, cy + 0.14, 0.32}});
  // A second wall on the other side hides a larger region.
  scene.world.boxes.push_back({{cx - 0.15, cy - 0.16, 0.0}, {cx + 0.15, cy - 0.08, 0.32}});
  scene.regions.push_back(makeRegion(scene.tag_p_W, geometry::Vec3(0.06, 0.06, 0.03), 600, true));
  scene.regions.push_back(
      makeRegion(geometry::Vec3(cx, cy - 0.26, 0.04), geometry::Vec3(0.08, 0.08, 0.04), 1500));
  return scene;
}

/// The same tag in the open, in full view of the home camera (paper Eq. 2 should fire).
inline OccludedTagScene visibleTagScene(const robot::RobotModel& robot) {
  const geometry::Vec3 eye = robot.cameraPose(homeJointState()).translation();
  OccludedTagScene scene;
  scene.tag_p_W = geometry::Vec3(eye.x(), eye.y() + 0.05, 0.02);
  scene.regions.push_back(makeRegion(scene.tag_p_W, geometry::Vec3(0.05, 0.05, 0.03), 300, true));
  return scene;
}

}  // namespace rfgrasp::plugin::testing
