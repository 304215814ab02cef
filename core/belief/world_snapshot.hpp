#pragma once
// WorldSnapshot: everything a planner plugin reasons over for one receding-horizon step, as
// plain values plus two abstract queries (clearance, occlusion). A snapshot is immutable and
// self-contained: the queries it holds are frozen copies of the map at the time it was taken,
// so a plugin may keep it, read it from any thread, and never sees OctoMap or PCL.
// mapping::makeWorldSnapshot (core/mapping/world_snapshot.hpp) fills one from a
// mapping::WorldMap.

#include <memory>
#include <vector>

#include "core/belief/clearance_query.hpp"
#include "core/belief/gaussian_region.hpp"
#include "core/belief/occlusion_query.hpp"
#include "core/common/error.hpp"
#include "core/geometry/joints.hpp"
#include "core/geometry/pose.hpp"
#include "core/hw/types.hpp"

namespace rfgrasp::belief {

/// What the RF localizer says about the target tag.
struct TagBelief {
  bool seen = false;  ///< false: no estimate yet (p_W and Sigma_p are meaningless)
  geometry::Vec3 p_W = geometry::Vec3::Zero();
  geometry::Mat3 Sigma_p = geometry::Mat3::Identity();  ///< m^2
};

struct WorldSnapshot {
  JointVector q = JointVector::Zero();                ///< joint state, rad
  geometry::Pose T_W_C = geometry::Pose::Identity();  ///< camera pose at q (as the engine got it)

  /// Occluded regions as Gaussians. When the tag is seen, regions[0] is region 1 of the paper:
  /// the cluster holding p_W, or a kTagPrior Gaussian at p_W with Σ_p when none does; the rest
  /// follow by decreasing voxel count. When the tag is not seen, all are clusters by size.
  std::vector<GaussianRegion> regions;
  std::vector<geometry::Vec3> frontiers_W;  ///< free voxels next to unknown space (centres)

  TagBelief tag;
  /// Fraction of the voxels of the 5 x 5 x 10 cm box centred at tag.p_W that the camera has
  /// observed (free or occupied): paper Eq. 2's Σ F(v) / |ν(p)|. 0 when the tag is not seen.
  double tag_visible_fraction = 0.0;

  hw::CameraIntrinsics intrinsics;
  double camera_far_m = 1.5;  ///< range the map integrates (frustum far plane for the planner)
  geometry::Aabb workspace_W{{0.25, -0.6, 0.0}, {1.05, 0.6, 0.4}};
  double table_height_m = 0.0;
  double voxel_size_m = 0.01;

  std::shared_ptr<const ClearanceQuery> clearance;  ///< never null in a valid snapshot
  std::shared_ptr<const OcclusionQuery> occlusion;  ///< never null in a valid snapshot

  /// The region the tag is in (regions[0]) when the tag is seen, else null.
  [[nodiscard]] const GaussianRegion* tagRegion() const {
    return tag.seen && !regions.empty() ? &regions.front() : nullptr;
  }

  /// Empty when the snapshot is consistent (queries set, finite values, symmetric covariances,
  /// region 1 first when the tag is seen); else a message naming what is wrong.
  [[nodiscard]] Expected<void> validate() const;
};

}  // namespace rfgrasp::belief
