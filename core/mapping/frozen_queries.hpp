#pragma once
// Internal: immutable copies of the map behind belief::OcclusionQuery and
// belief::ClearanceQuery, so a WorldSnapshot stays valid whatever the map does next.

#include <cstdint>
#include <vector>

#include "core/belief/clearance_query.hpp"
#include "core/belief/occlusion_query.hpp"
#include "core/mapping/world_map.hpp"

namespace rfgrasp::mapping::detail {

/// The occupied voxels of the map box; rays are traversed with the 3-D DDA.
class FrozenOccupancy final : public belief::OcclusionQuery {
 public:
  FrozenOccupancy(GridInfo grid, std::vector<std::uint8_t> occupied);
  [[nodiscard]] double firstOccupiedRange(const geometry::Vec3& origin_W,
                                          const geometry::Vec3& direction_W,
                                          double max_range_m) const override;

 private:
  GridInfo grid_;
  std::vector<std::uint8_t> occupied_;  ///< 1 where occupied, x fastest
};

/// A distance field: per voxel the distance (m) of its centre to the nearest occupied voxel's
/// centre and that voxel, as dynamicEDT3D computed them.
class FrozenDistanceField final : public belief::ClearanceQuery {
 public:
  struct Cell {
    float distance_m = 0.0f;
    std::int16_t obstacle[3] = {-1, -1, -1};  ///< grid index of the nearest occupied voxel
  };
  /// `obstacle_box` is the box outside which nothing is occupied (the map box).
  FrozenDistanceField(GridInfo grid, std::vector<Cell> cells, double max_distance_m,
                      geometry::Aabb obstacle_box);
  [[nodiscard]] double distance(const geometry::Vec3& p_W,
                                geometry::Vec3* gradient_W) const override;
  [[nodiscard]] double maxDistance() const override { return max_distance_m_; }

 private:
  double insideDistance(const geometry::Vec3& p_W, geometry::Vec3* gradient_W) const;

  GridInfo grid_;
  std::vector<Cell> cells_;
  double max_distance_m_;
  geometry::Aabb obstacle_box_;
  geometry::Aabb field_box_;
};

}  // namespace rfgrasp::mapping::detail
