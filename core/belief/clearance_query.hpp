#pragma once
// Clearance: distance from a point to the nearest occupied voxel of the map, for the planner's
// collision constraints. Implemented by mapping::WorldMap (a distance field); plugins see only
// this interface.

#include "core/geometry/pose.hpp"

namespace rfgrasp::belief {

class ClearanceQuery {
 public:
  virtual ~ClearanceQuery() = default;

  /// Distance in metres from p_W to the nearest occupied voxel (taken as a solid cube), 0 inside
  /// one, clamped at maxDistance() when nothing occupied is nearer. When `gradient_W` is not null
  /// it receives d distance / d p_W: a unit vector pointing away from the nearest occupied voxel,
  /// or zero where the distance is clamped or 0. The function is continuous in p_W and its
  /// gradient is exact for the distance to the voxel it names; across the boundary between two
  /// nearest voxels it may jump (as any distance field's does).
  /// Points outside the field's box get a conservative (never larger than true) value.
  [[nodiscard]] virtual double distance(const geometry::Vec3& p_W,
                                        geometry::Vec3* gradient_W = nullptr) const = 0;

  /// Distances at and beyond this value mean "nothing occupied within it".
  [[nodiscard]] virtual double maxDistance() const = 0;
};

}  // namespace rfgrasp::belief
