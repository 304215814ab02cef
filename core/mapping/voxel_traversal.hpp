#pragma once
// Internal: voxel traversal of a segment through a dense grid (Amanatides & Woo's 3-D DDA), in
// grid coordinates where voxel (i, j, k) spans [i, i + 1) x [j, j + 1) x [k, k + 1) and the grid
// is [0, size). Shared by integration (free-space rays) and the occlusion query.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

namespace rfgrasp::mapping::detail {

/// Clips the segment a + t (b - a), t in [0, 1], to the grid box; false when it misses it.
inline bool clipToGrid(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                       const Eigen::Vector3i& size, double& t0, double& t1) {
  t0 = 0.0;
  t1 = 1.0;
  const Eigen::Vector3d d = b - a;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-12) {
      if (a[i] < 0.0 || a[i] >= size[i]) return false;
      continue;
    }
    double ta = (0.0 - a[i]) / d[i];
    double tb = (size[i] - a[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 < t1;
}

inline Eigen::Vector3i cellOf(const Eigen::Vector3d& g, const Eigen::Vector3i& size) {
  Eigen::Vector3i c;
  for (int i = 0; i < 3; ++i) c[i] = std::clamp(static_cast<int>(std::floor(g[i])), 0, size[i] - 1);
  return c;
}

/// Visits, in order, the voxels that the part [t0, t1] of the segment a + t (b - a) crosses
/// (as returned by clipToGrid). visit(cell, t_enter) returns false to stop; the traversal
/// ends in the voxel holding the point at t1. Returns false when stopped by the visitor.
template <typename Visit>
bool traverseGrid(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3i& size,
                  double t0, double t1, Visit&& visit) {
  const Eigen::Vector3d d = b - a;
  Eigen::Vector3i cell = cellOf(a + d * t0, size);
  const Eigen::Vector3i last = cellOf(a + d * t1, size);
  Eigen::Vector3i step;
  Eigen::Vector3d t_max, t_delta;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (d[i] > 0.0) {
      step[i] = 1;
      t_delta[i] = 1.0 / d[i];
      t_max[i] = (cell[i] + 1 - a[i]) / d[i];
    } else if (d[i] < 0.0) {
      step[i] = -1;
      t_delta[i] = -1.0 / d[i];
      t_max[i] = (cell[i] - a[i]) / d[i];
    } else {
      step[i] = 0;
      t_delta[i] = kInf;
      t_max[i] = kInf;
    }
  }
  double t = t0;
  const int max_steps = (last - cell).cwiseAbs().sum() + 3;
  for (int n = 0; n < max_steps; ++n) {
    if (!visit(cell, t)) return false;
    if (cell == last) break;
    int axis = 0;
    if (t_max[1] < t_max[axis]) axis = 1;
    if (t_max[2] < t_max[axis]) axis = 2;
    t = t_max[axis];
    if (t > t1) break;
    cell[axis] += step[axis];
    if (cell[axis] < 0 || cell[axis] >= size[axis]) break;
    t_max[axis] += t_delta[axis];
  }
  return true;
}

}  // namespace rfgrasp::mapping::detail
