#pragma once
// Assembles a belief::WorldSnapshot, the planner plugins' input, from the world map. The type is
// declared in core/belief (world_snapshot.hpp there), free of OctoMap, so that the SDK and the
// plugins see plain values only; filling it needs the map, which lives here.

#include "core/belief/world_snapshot.hpp"
#include "core/mapping/world_map.hpp"

namespace rfgrasp::mapping {

struct SnapshotInputs {
  JointVector q = JointVector::Zero();
  geometry::Pose T_W_C = geometry::Pose::Identity();  ///< camera pose at q
  hw::CameraIntrinsics intrinsics;
  belief::TagBelief tag;
  RegionOptions regions;
  /// ν(p) of paper Eq. 2.
  geometry::Vec3 visibility_box_m = geometry::Vec3(0.05, 0.05, 0.10);
};

/// Regions (region 1 first when the tag is seen), frontiers, the visible fraction around the
/// tag, and frozen clearance and occlusion queries. Updates the map's distance field. Errors
/// (kInvalidArgument) for a non-finite q or tag estimate.
Expected<belief::WorldSnapshot> makeWorldSnapshot(WorldMap& map, const SnapshotInputs& inputs);

}  // namespace rfgrasp::mapping
