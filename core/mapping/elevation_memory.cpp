#include "core/mapping/elevation_memory.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace rfgrasp::mapping {

using vision::buildHeightmaps;
using vision::checkHeightmapSpec;
using vision::checkRgbdFrame;
using vision::Heightmaps;
using vision::HeightmapSpec;

using geometry::Vec3;

ElevationMemory::ElevationMemory(const HeightmapSpec& spec) : spec_(spec) {
  spec_.max_fill_passes = 0;
  map_.origin_W = spec.origin_W;
  map_.resolution_m = spec.resolution_m;
  map_.width_px = spec.width_px;
  map_.height_px = spec.height_px;
  clear();
}

Expected<ElevationMemory> ElevationMemory::create(const HeightmapSpec& spec) {
  // A bad grid fails here, not at the first frame.
  if (auto ok = checkHeightmapSpec(spec); !ok) {
    return std::unexpected(ok.error().withContext("elevation memory"));
  }
  return ElevationMemory(spec);
}

void ElevationMemory::clear() {
  const std::size_t cells = static_cast<std::size_t>(map_.width_px) * map_.height_px;
  map_.height_m.assign(cells, 0.0f);
  map_.known.assign(cells, 0);
  map_.rgb.clear();
  bound_m_.assign(cells, std::numeric_limits<float>::infinity());
}

Expected<void> ElevationMemory::observe(const hw::RgbdFrame& frame, std::optional<Disc> hidden) {
  if (auto ok = checkRgbdFrame(frame); !ok) return ok;
  carve(frame);
  auto seen = buildHeightmaps(std::span<const hw::RgbdFrame>(&frame, 1), spec_);
  // With the grid and the frame sound, the only failure left: no point of the frame on the
  // grid (the camera looked away), so nothing to update.
  if (!seen) return {};
  for (int row = 0; row < map_.height_px; ++row) {
    for (int col = 0; col < map_.width_px; ++col) {
      const std::size_t i = map_.index(row, col);
      if (!seen->known[i]) continue;
      if (hidden &&
          (map_.pixelCenter_W(row, col) - hidden->center_W).head<2>().norm() <= hidden->radius_m) {
        continue;
      }
      // Lower than before: only where the frame's rays pass through where the old top was.
      // Else the frame saw part of the cell below its top (the top out of the image, or hidden
      // behind something nearer the camera): a wall at the edge of a view shows only its foot.
      if (map_.known[i] == kSeen && seen->height_m[i] < map_.height_m[i] - kLowerEvidence_m &&
          !freeAt(frame, row, col, map_.height_m[i])) {
        continue;
      }
      map_.known[i] = kSeen;
      map_.height_m[i] = seen->height_m[i];
    }
  }
  return {};
}

bool ElevationMemory::freeAt(const hw::RgbdFrame& frame, int row, int col, float height_m) const {
  const auto& k = frame.intrinsics;
  const geometry::Pose T_C_W = frame.T_W_C.inverse();
  const Vec3 c = map_.pixelCenter_W(row, col);
  const double z = map_.origin_W.z() + height_m;
  // The cell's centre and four points near its corners, at the old top's height.
  const double a = 0.4 * map_.resolution_m;
  for (const auto& [dx, dy] :
       std::array<std::pair<double, double>, 5>{{{0.0, 0.0}, {-a, -a}, {a, -a}, {-a, a}, {a, a}}}) {
    const Vec3 p_C = T_C_W * Vec3(c.x() + dx, c.y() + dy, z);
    if (p_C.z() <= k.depth_min_m) return false;
    const long u = std::lround(k.fx_px * p_C.x() / p_C.z() + k.cx_px);
    const long v = std::lround(k.fy_px * p_C.y() / p_C.z() + k.cy_px);
    if (u < 0 || v < 0 || u >= k.width_px || v >= k.height_px) return false;
    const float d = frame.depth_m[static_cast<std::size_t>(v) * k.width_px + u];
    if (!(d >= k.depth_min_m && d <= k.depth_max_m)) return false;
    if (d < p_C.z() + kLowerEvidence_m) return false;
  }
  return true;
}

void ElevationMemory::carve(const hw::RgbdFrame& frame) {
  const auto& k = frame.intrinsics;
  const Vec3 eye = frame.T_W_C.translation();
  const double table = map_.origin_W.z();
  const double res = map_.resolution_m;
  for (int v = kRayStride / 2; v < k.height_px; v += kRayStride) {
    for (int u = kRayStride / 2; u < k.width_px; u += kRayStride) {
      const float d = frame.depth_m[static_cast<std::size_t>(v) * k.width_px + u];
      if (!(d >= k.depth_min_m && d <= k.depth_max_m)) continue;
      const Vec3 hit =
          frame.T_W_C * Vec3((u - k.cx_px) / k.fx_px * d, (v - k.cy_px) / k.fy_px * d, d);
      const Vec3 ray = hit - eye;
      const double length = ray.norm();
      if (length <= kRayStop_m) continue;
      const Vec3 end = hit - ray * (kRayStop_m / length);
      // Half-cell steps in x, y; each bound is the ray's height a step further on (it only
      // descends toward the surface it met, or rises no more than a step's worth).
      const int steps =
          std::max(1, static_cast<int>(std::ceil((end - eye).head<2>().norm() / (0.5 * res))));
      const double dz = std::abs(end.z() - eye.z()) / steps;
      for (int s = 0; s <= steps; ++s) {
        const Vec3 p = eye + (end - eye) * (static_cast<double>(s) / steps);
        const double h = p.z() - table - dz;
        if (h < 0.0) break;
        const int col = static_cast<int>(std::floor((p.x() - map_.origin_W.x()) / res));
        const int row = static_cast<int>(std::floor((p.y() - map_.origin_W.y()) / res));
        if (col < 0 || row < 0 || col >= map_.width_px || row >= map_.height_px) continue;
        float& b = bound_m_[map_.index(row, col)];
        b = std::min(b, static_cast<float>(h));
      }
    }
  }
}

namespace {

// The cell range (inclusive) that a box [lo, hi] of world x or y overlaps, clamped to the grid.
std::array<int, 2> cellRange(double lo, double hi, double origin, double res, int n) {
  const int a = std::max(0, static_cast<int>(std::floor((lo - origin) / res)));
  const int b = std::min(n - 1, static_cast<int>(std::floor((hi - origin) / res)));
  return {a, b};
}

// Calls visit(index) for each cell of `map` whose centre lies within `radius_m` (in x, y) of the
// segment from a_W to b_W (a disc where they coincide).
template <class Visit>
void forEachCellNear(const Heightmaps& map, const geometry::Vec3& a_W, const geometry::Vec3& b_W,
                     double radius_m, Visit visit) {
  const Eigen::Vector2d a = a_W.head<2>(), b = b_W.head<2>();
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double r = std::max(0.0, radius_m);
  const double res = map.resolution_m;
  const auto cols = cellRange(std::min(a.x(), b.x()) - r, std::max(a.x(), b.x()) + r,
                              map.origin_W.x(), res, map.width_px);
  const auto rows = cellRange(std::min(a.y(), b.y()) - r, std::max(a.y(), b.y()) + r,
                              map.origin_W.y(), res, map.height_px);
  for (int row = rows[0]; row <= rows[1]; ++row) {
    for (int col = cols[0]; col <= cols[1]; ++col) {
      const Eigen::Vector2d p = map.pixelCenter_W(row, col).head<2>();
      const double s = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      if ((p - (a + s * ab)).norm() > r) continue;
      visit(map.index(row, col));
    }
  }
}

}  // namespace

ElevationMemory::Area ElevationMemory::along(const geometry::Vec3& a_W, const geometry::Vec3& b_W,
                                             double radius_m) const {
  Area area;
  forEachCellNear(map_, a_W, b_W, radius_m, [&](std::size_t i) {
    ++area.cells;
    if (map_.known[i] == kUnseen) {
      if (area.unseen++ == 0) area.unseen_bound_m = bound_m_[i];
      area.unseen_bound_m = std::max(area.unseen_bound_m, bound_m_[i]);
      return;
    }
    if (map_.known[i] == kMarked) ++area.marked;
    area.max_height_m = std::max(area.max_height_m, map_.height_m[i]);
  });
  return area;
}

float ElevationMemory::maxHeight() const {
  float top = 0.0f;
  for (std::size_t i = 0; i < map_.known.size(); ++i) {
    if (map_.known[i] == kSeen) top = std::max(top, map_.height_m[i]);
  }
  return top;
}

void ElevationMemory::markOccupied(const geometry::Vec3& center_W, double radius_m,
                                   float height_m) {
  forEachCellNear(map_, center_W, center_W, radius_m, [&](std::size_t i) {
    map_.height_m[i] = map_.known[i] ? std::max(map_.height_m[i], height_m) : height_m;
    map_.known[i] = kMarked;
  });
}

}  // namespace rfgrasp::mapping
