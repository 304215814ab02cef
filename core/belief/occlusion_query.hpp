#pragma once
// Occlusion: how far a camera ray travels before it meets an occupied voxel. The observation
// model uses it to truncate the camera frustum by the occluders (a point behind an observed
// surface is outside the visible volume). Implemented by mapping::WorldMap.

#include <limits>

#include "core/geometry/pose.hpp"

namespace rfgrasp::belief {

class OcclusionQuery {
 public:
  virtual ~OcclusionQuery() = default;

  /// Range in metres from origin_W along the unit direction direction_W to the entry point of
  /// the first occupied voxel, searching up to max_range_m; kNoHit when none is met within it.
  /// Unknown voxels do not block (optimistic, as in Kahn et al.). A ray starting inside an
  /// occupied voxel returns 0.
  [[nodiscard]] virtual double firstOccupiedRange(const geometry::Vec3& origin_W,
                                                  const geometry::Vec3& direction_W,
                                                  double max_range_m) const = 0;

  static constexpr double kNoHit = std::numeric_limits<double>::infinity();
};

}  // namespace rfgrasp::belief
