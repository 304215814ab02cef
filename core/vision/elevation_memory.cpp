#include "core/vision/elevation_memory.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace rfgrasp::vision {

ElevationMemory::ElevationMemory(const HeightmapSpec& spec) : spec_(spec) {
  spec_.max_fill_passes = 0;
  map_.origin_W = spec.origin_W;
  map_.resolution_m = spec.resolution_m;
  map_.width_px = spec.width_px;
  map_.height_px = spec.height_px;
  clear();
}

Expected<ElevationMemory> ElevationMemory::create(const HeightmapSpec& spec) {
  // buildHeightmaps checks the spec too, but a bad one should fail here, not at the first frame.
  if (!(spec.resolution_m > 0.0) || !std::isfinite(spec.resolution_m) || spec.width_px <= 0 ||
      spec.height_px <= 0 || spec.width_px > 20000 || spec.height_px > 20000 ||
      !spec.origin_W.allFinite()) {
    return fail(ErrorCode::kInvalidArgument,
                "elevation memory: the grid needs a positive resolution, 1..20000 cells a side "
                "and a finite origin");
  }
  return ElevationMemory(spec);
}

void ElevationMemory::clear() {
  const std::size_t cells = static_cast<std::size_t>(map_.width_px) * map_.height_px;
  map_.height_m.assign(cells, 0.0f);
  map_.known.assign(cells, 0);
  map_.rgb.clear();
}

Expected<void> ElevationMemory::observe(const hw::RgbdFrame& frame) {
  auto seen = buildHeightmaps(std::span<const hw::RgbdFrame>(&frame, 1), spec_);
  if (!seen) {
    // No point of the frame on the grid (the camera looked away): nothing to update.
    if (frame.depth_m.size() == static_cast<std::size_t>(frame.intrinsics.width_px) *
                                    frame.intrinsics.height_px &&
        frame.rgb.size() == 3 * frame.depth_m.size()) {
      return {};
    }
    return std::unexpected(seen.error());
  }
  for (std::size_t i = 0; i < map_.known.size(); ++i) {
    if (!seen->known[i]) continue;
    map_.known[i] = 1;
    map_.height_m[i] = seen->height_m[i];
  }
  return {};
}

namespace {

// The cell range (inclusive) that a box [lo, hi] of world x or y overlaps, clamped to the grid.
std::array<int, 2> cellRange(double lo, double hi, double origin, double res, int n) {
  const int a = std::max(0, static_cast<int>(std::floor((lo - origin) / res)));
  const int b = std::min(n - 1, static_cast<int>(std::floor((hi - origin) / res)));
  return {a, b};
}

}  // namespace

ElevationMemory::Area ElevationMemory::along(const geometry::Vec3& a_W,
                                             const geometry::Vec3& b_W, double radius_m) const {
  Area area;
  const Eigen::Vector2d a = a_W.head<2>(), b = b_W.head<2>();
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double r = std::max(0.0, radius_m);
  const double res = map_.resolution_m;
  const auto cols = cellRange(std::min(a.x(), b.x()) - r, std::max(a.x(), b.x()) + r,
                              map_.origin_W.x(), res, map_.width_px);
  const auto rows = cellRange(std::min(a.y(), b.y()) - r, std::max(a.y(), b.y()) + r,
                              map_.origin_W.y(), res, map_.height_px);
  for (int row = rows[0]; row <= rows[1]; ++row) {
    for (int col = cols[0]; col <= cols[1]; ++col) {
      const Eigen::Vector2d p = map_.pixelCenter_W(row, col).head<2>();
      const double s = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      if ((p - (a + s * ab)).norm() > r) continue;
      const std::size_t i = map_.index(row, col);
      ++area.cells;
      if (!map_.known[i]) {
        ++area.unseen;
        continue;
      }
      area.max_height_m = std::max(area.max_height_m, map_.height_m[i]);
    }
  }
  return area;
}

float ElevationMemory::maxHeight() const {
  float top = 0.0f;
  for (std::size_t i = 0; i < map_.known.size(); ++i) {
    if (map_.known[i]) top = std::max(top, map_.height_m[i]);
  }
  return top;
}

void ElevationMemory::markOccupied(const geometry::Vec3& center_W, double radius_m,
                                   float height_m) {
  const double r = std::max(0.0, radius_m);
  const double res = map_.resolution_m;
  const auto cols = cellRange(center_W.x() - r, center_W.x() + r, map_.origin_W.x(), res,
                              map_.width_px);
  const auto rows = cellRange(center_W.y() - r, center_W.y() + r, map_.origin_W.y(), res,
                              map_.height_px);
  for (int row = rows[0]; row <= rows[1]; ++row) {
    for (int col = cols[0]; col <= cols[1]; ++col) {
      if ((map_.pixelCenter_W(row, col) - center_W).head<2>().norm() > r) continue;
      const std::size_t i = map_.index(row, col);
      map_.height_m[i] = map_.known[i] ? std::max(map_.height_m[i], height_m) : height_m;
      map_.known[i] = 1;
    }
  }
}

}  // namespace rfgrasp::vision
