#include "core/mapping/frozen_queries.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/mapping/voxel_traversal.hpp"

namespace rfgrasp::mapping::detail {

namespace {

std::size_t flatIndex(const Eigen::Vector3i& c, const Eigen::Vector3i& size) {
  return static_cast<std::size_t>(c.x()) +
         static_cast<std::size_t>(size.x()) *
             (static_cast<std::size_t>(c.y()) +
              static_cast<std::size_t>(size.y()) * static_cast<std::size_t>(c.z()));
}

geometry::Vec3 clampToBox(const geometry::Vec3& p, const geometry::Aabb& box) {
  return p.cwiseMax(box.min).cwiseMin(box.max);
}

}  // namespace

FrozenOccupancy::FrozenOccupancy(GridInfo grid, std::vector<std::uint8_t> occupied)
    : grid_(std::move(grid)), occupied_(std::move(occupied)) {}

double FrozenOccupancy::firstOccupiedRange(const geometry::Vec3& origin_W,
                                           const geometry::Vec3& direction_W,
                                           double max_range_m) const {
  if (!(max_range_m > 0.0) || !origin_W.allFinite() || !direction_W.allFinite()) return kNoHit;
  const double n = direction_W.norm();
  if (n < 1e-12) return kNoHit;
  const geometry::Vec3 dir = direction_W / n;
  const Eigen::Vector3d a = (origin_W - grid_.origin_W) / grid_.voxel_size_m;
  const Eigen::Vector3d b = a + dir * (max_range_m / grid_.voxel_size_m);
  double t0 = 0.0, t1 = 1.0;
  if (!clipToGrid(a, b, grid_.size, t0, t1)) return kNoHit;
  double hit_t = -1.0;
  traverseGrid(a, b, grid_.size, t0, t1, [&](const Eigen::Vector3i& c, double t) {
    if (occupied_[flatIndex(c, grid_.size)] != 0) {
      hit_t = t;
      return false;
    }
    return true;
  });
  return hit_t < 0.0 ? kNoHit : hit_t * max_range_m;
}

FrozenDistanceField::FrozenDistanceField(GridInfo grid, std::vector<Cell> cells,
                                         double max_distance_m, geometry::Aabb obstacle_box)
    : grid_(std::move(grid)),
      cells_(std::move(cells)),
      max_distance_m_(max_distance_m),
      obstacle_box_(obstacle_box) {
  field_box_.min = grid_.origin_W;
  field_box_.max = grid_.origin_W + grid_.size.cast<double>() * grid_.voxel_size_m;
}

double FrozenDistanceField::insideDistance(const geometry::Vec3& p_W,
                                           geometry::Vec3* gradient_W) const {
  const Eigen::Vector3d g = (p_W - grid_.origin_W) / grid_.voxel_size_m;
  const Eigen::Vector3i c = cellOf(g, grid_.size);
  const Cell& cell = cells_[flatIndex(c, grid_.size)];
  if (gradient_W) gradient_W->setZero();
  if (cell.obstacle[0] < 0) return max_distance_m_;
  const geometry::Vec3 o = grid_.center(cell.obstacle[0], cell.obstacle[1], cell.obstacle[2]);
  // Distance to the obstacle voxel as a solid cube of side h.
  const geometry::Vec3 delta = p_W - o;
  const geometry::Vec3 outside =
      (delta.cwiseAbs().array() - 0.5 * grid_.voxel_size_m).cwiseMax(0.0).matrix();
  const double d = outside.norm();
  if (d <= 0.0) return 0.0;
  if (d >= max_distance_m_) return max_distance_m_;
  if (gradient_W) *gradient_W = outside.cwiseProduct(delta.cwiseSign()) / d;
  return d;
}

double FrozenDistanceField::distance(const geometry::Vec3& p_W, geometry::Vec3* gradient_W) const {
  if (gradient_W) gradient_W->setZero();
  if (!p_W.allFinite()) return 0.0;
  if (field_box_.contains(p_W)) return insideDistance(p_W, gradient_W);
  // Outside the field: nothing occupied lies outside the map box, so the distance to that box
  // is a lower bound; once it reaches the clamp the answer is exact.
  const geometry::Vec3 to_box = p_W - clampToBox(p_W, obstacle_box_);
  const double box_distance = to_box.norm();
  if (box_distance >= max_distance_m_) return max_distance_m_;
  // Within the clamp distance of the map box but outside the field (only where the field was
  // grown by less than the clamp distance): the triangle inequality through the nearest field
  // point gives a second lower bound.
  const geometry::Vec3 c = clampToBox(p_W, field_box_);
  const double step = (p_W - c).norm();
  geometry::Vec3 g_c;
  const double d_c = insideDistance(c, &g_c);
  if (d_c - step > box_distance) {
    if (gradient_W) *gradient_W = g_c;
    return d_c - step;
  }
  if (gradient_W && box_distance > 0.0) *gradient_W = to_box / box_distance;
  return box_distance;
}

}  // namespace rfgrasp::mapping::detail
