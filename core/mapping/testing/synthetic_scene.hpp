#pragma once
// Test and benchmark support: an analytic scene (a table plane and axis-aligned boxes) with an
// exact depth renderer and exact ground truth, so mapping results can be checked against known
// answers. Not linked into the daemon.

#include <cstdint>
#include <optional>
#include <vector>

#include "core/geometry/pose.hpp"
#include "core/hw/types.hpp"

namespace rfgrasp::mapping::testing {

struct SyntheticScene {
  double table_height_m = 0.0;
  /// The table top's extent in x and y; rays that miss it (and every box) see nothing (depth 0).
  geometry::Aabb table_area_W{{0.0, -0.9, 0.0}, {1.4, 0.9, 0.0}};
  std::vector<geometry::Aabb> boxes;

  /// Range along the unit ray o + t d of the first surface (box or table top), if any.
  [[nodiscard]] std::optional<double> raycast(const geometry::Vec3& o,
                                              const geometry::Vec3& d) const;
  /// Whether p is inside a box or below the table top.
  [[nodiscard]] bool insideSolid(const geometry::Vec3& p) const;
  /// Whether the closed cube of side h centred at c meets a surface (the table top or a box's
  /// boundary).
  [[nodiscard]] bool voxelTouchesSurface(const geometry::Vec3& c, double h) const;
  /// Whether the segment from `eye` to p reaches p without crossing a surface.
  [[nodiscard]] bool visibleFrom(const geometry::Vec3& eye, const geometry::Vec3& p) const;
};

/// Renders a depth image (z-depth, 0 where nothing is hit or the hit is beyond the camera's
/// maximum depth / below its minimum) of the scene from T_W_C. With noise_sigma_m > 0, adds
/// Gaussian noise scaled by (z / 0.7 m)^2 (a stereo camera's error growth) from `seed`.
hw::RgbdFrame renderDepth(const SyntheticScene& scene, const hw::CameraIntrinsics& intrinsics,
                          const geometry::Pose& T_W_C, double noise_sigma_m = 0.0,
                          std::uint64_t seed = 1);

/// Optical-frame camera pose (z forward, x right, y down) at `eye` looking at `target`, the
/// image's up direction as close to `up_W` as possible.
geometry::Pose lookAt(const geometry::Vec3& eye, const geometry::Vec3& target,
                      const geometry::Vec3& up_W = geometry::Vec3::UnitZ());

/// Ground truth of one voxel as a single camera view should classify it.
enum class TruthClass {
  /// Centre behind the camera, outside the image or beyond the range limit, or its pixel sees
  /// nothing the camera can measure (depth 0).
  kOutsideView,
  // Along the camera ray through the voxel's centre, which meets the first surface at r_hit:
  kFree,       ///< centre more than half a voxel diagonal before r_hit, no surface in the voxel
  kOccupied,   ///< the hit point at r_hit lies in the voxel
  kOccluded,   ///< centre more than half a voxel diagonal behind r_hit, every corner hidden
  kAmbiguous,  ///< anything else: the voxel straddles a surface or a shadow boundary
};

/// Classifies the voxel of side h centred at `center_W` for one view from T_W_C, along the
/// camera ray through the centre (range limit: Euclidean, as the map's).
TruthClass truthInView(const SyntheticScene& scene, const hw::CameraIntrinsics& intrinsics,
                       const geometry::Pose& T_W_C, double max_range_m,
                       const geometry::Vec3& center_W, double h);

/// Exact distance from p to the axis-aligned box (0 inside).
double distanceToBox(const geometry::Vec3& p, const geometry::Aabb& box);

}  // namespace rfgrasp::mapping::testing
