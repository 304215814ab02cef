// WorldMap: OctoMap integration, the dense state mirror, shadows, regions, frontiers,
// visibility and the distance field. OctoMap and dynamicEDT3D headers stay in this file.
#include "core/mapping/world_map.hpp"

#include <dynamicEDT3D/dynamicEDT3D.h>
#include <fmt/format.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "core/belief/observation_model.hpp"
#include "core/mapping/clustering.hpp"
#include "core/mapping/frozen_queries.hpp"
#include "core/mapping/voxel_traversal.hpp"

namespace rfgrasp::mapping {

using geometry::Vec3;

namespace {

constexpr std::uint8_t kShadowed = 1;
constexpr std::int64_t kMaxCells = 64'000'000;  // 1 cm over 4 x 4 x 4 m: beyond any cell

bool finite(double v) { return std::isfinite(v); }

Expected<void> validateFrame(const hw::RgbdFrame& frame, const geometry::Pose& T_W_C) {
  const auto& in = frame.intrinsics;
  if (in.width_px <= 0 || in.height_px <= 0)
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("depth frame: image size must be positive (got {}x{} px)", in.width_px,
                            in.height_px));
  if (!(in.fx_px > 0.0) || !(in.fy_px > 0.0) || !finite(in.fx_px) || !finite(in.fy_px) ||
      !finite(in.cx_px) || !finite(in.cy_px))
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("depth frame: intrinsics need finite, positive focal lengths (got "
                            "fx {} fy {} cx {} cy {})",
                            in.fx_px, in.fy_px, in.cx_px, in.cy_px));
  if (!(in.depth_min_m >= 0.0) || !(in.depth_max_m > in.depth_min_m))
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("depth frame: depth range must satisfy 0 <= min < max (got {} .. {} "
                            "m)",
                            in.depth_min_m, in.depth_max_m));
  const std::size_t pixels =
      static_cast<std::size_t>(in.width_px) * static_cast<std::size_t>(in.height_px);
  if (frame.depth_m.size() != pixels)
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("depth frame: depth image has {} values, expected {}x{} = {}",
                            frame.depth_m.size(), in.width_px, in.height_px, pixels));
  if (!frame.rgb.empty() && frame.rgb.size() != pixels * 3)
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("depth frame: colour image has {} bytes, expected {}x{}x3 = {} (or "
                            "none)",
                            frame.rgb.size(), in.width_px, in.height_px, pixels * 3));
  if (!T_W_C.matrix().allFinite())
    return fail(ErrorCode::kInvalidArgument, "depth frame: camera pose T_W_C is not finite");
  const geometry::Mat3 R = T_W_C.linear();
  if ((R.transpose() * R - geometry::Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      R.determinant() < 0.0)
    return fail(ErrorCode::kInvalidArgument,
                "depth frame: camera pose T_W_C has a rotation that is not orthonormal");
  return {};
}

}  // namespace

Expected<void> MapConfig::validate() const {
  if (!(voxel_size_m >= 0.002 && voxel_size_m <= 0.2))
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("map: voxel_size_m must be in [0.002, 0.2] (got {})", voxel_size_m));
  if (!workspace_W.valid() || !workspace_W.min.allFinite() || !workspace_W.max.allFinite())
    return fail(ErrorCode::kInvalidArgument,
                "map: workspace bounds must be finite with min < max on every axis");
  if (!finite(table_height_m))
    return fail(ErrorCode::kInvalidArgument, "map: table_height_m must be finite");
  const double top = region_max_height_m.value_or(workspace_W.max.z());
  if (!(top > table_height_m))
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("map: the region height bound {} m must be above the table at {} m",
                            top, table_height_m));
  if (!(margin_m >= 0.0 && margin_m <= 1.0))
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("map: margin_m must be in [0, 1] (got {})", margin_m));
  if (!(max_range_m > 0.0) || !finite(max_range_m))
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("map: max_range_m must be > 0 (got {})", max_range_m));
  if (pixel_stride < 1)
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("map: pixel_stride must be >= 1 (got {})", pixel_stride));
  if (!(prob_hit > 0.5 && prob_hit < 1.0) || !(prob_miss > 0.0 && prob_miss < 0.5))
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("map: need 0.5 < prob_hit < 1 and 0 < prob_miss < 0.5 (got {}, {})",
                            prob_hit, prob_miss));
  if (!(clamp_min > 0.0 && clamp_min < 0.5 && clamp_max > 0.5 && clamp_max < 1.0))
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("map: need 0 < clamp_min < 0.5 < clamp_max < 1 (got {}, {})", clamp_min,
                            clamp_max));
  if (!(clearance_max_distance_m > 0.0 && clearance_max_distance_m <= 2.0))
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("map: clearance_max_distance_m must be in (0, 2] (got {})",
                            clearance_max_distance_m));
  const Vec3 extent = workspace_W.max - workspace_W.min + Vec3::Constant(2 * margin_m);
  const double cells = (extent / voxel_size_m).prod();
  if (cells > static_cast<double>(kMaxCells))
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("map: the workspace holds {:.0f} voxels at {} m, more than {}; use "
                            "larger voxels",
                            cells, voxel_size_m, kMaxCells));
  return {};
}

struct WorldMap::Impl {
  MapConfig config;
  GridInfo grid;
  geometry::Aabb map_box;      // the grid's extent in the world
  octomap::OcTreeKey key_min;  // key of grid voxel (0, 0, 0)
  std::unique_ptr<octomap::OcTree> tree;
  float clamp_min_log = 0.0f, clamp_max_log = 0.0f;

  // Distance field over the map grid grown by edt_pad voxels on every side, fed with the
  // voxels whose occupancy changed since its last update.
  std::unique_ptr<DynamicEDT3D> edt;
  GridInfo edt_grid;
  int edt_pad = 0;
  std::vector<std::uint8_t> edt_occupied;  // over the map grid: what the EDT holds now
  std::vector<int> edt_changes;            // map voxels whose state changed since then
  std::vector<std::uint8_t> edt_change_mark;
  // The last frozen queries, handed out again while nothing has changed.
  std::shared_ptr<const belief::ClearanceQuery> last_clearance;
  std::shared_ptr<const belief::OcclusionQuery> last_occlusion;

  // Dense mirror over the grid (x fastest).
  std::vector<std::uint8_t> state;  // VoxelState
  std::vector<float> log_odds;      // the tree's value where state != unknown
  std::vector<std::uint8_t> flags;  // kShadowed
  std::vector<std::uint32_t> hit_stamp;
  std::uint32_t stamp = 0;
  std::vector<int> free_list, hit_list;
  // Range per metre of depth of every pixel, sqrt(x^2 + y^2 + 1), for `scale_for`.
  std::vector<float> range_scale;
  hw::CameraIntrinsics scale_for{0, 0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};

  // Voxels whose centres are in the workspace, above the table and below the height bound.
  Eigen::Vector3i region_lo = Eigen::Vector3i::Zero(), region_hi = Eigen::Vector3i::Zero();
  int frames = 0;

  [[nodiscard]] std::size_t flat(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(grid.size.x()) *
               (static_cast<std::size_t>(j) +
                static_cast<std::size_t>(grid.size.y()) * static_cast<std::size_t>(k));
  }
  [[nodiscard]] std::size_t flat(const Eigen::Vector3i& c) const { return flat(c[0], c[1], c[2]); }
  [[nodiscard]] Eigen::Vector3i unflat(std::size_t n) const {
    const int i = static_cast<int>(n % grid.size.x());
    const std::size_t r = n / grid.size.x();
    return {i, static_cast<int>(r % grid.size.y()), static_cast<int>(r / grid.size.y())};
  }
  [[nodiscard]] octomap::OcTreeKey keyOf(const Eigen::Vector3i& c) const {
    return octomap::OcTreeKey(static_cast<octomap::key_type>(key_min[0] + c[0]),
                              static_cast<octomap::key_type>(key_min[1] + c[1]),
                              static_cast<octomap::key_type>(key_min[2] + c[2]));
  }
  /// Grid coordinates (voxel units, continuous) of a world point.
  [[nodiscard]] Eigen::Vector3d gridCoord(const Vec3& p_W) const {
    return (p_W - grid.origin_W) / grid.voxel_size_m;
  }
  [[nodiscard]] bool cellOf(const Vec3& p_W, Eigen::Vector3i& c) const {
    const Eigen::Vector3d g = gridCoord(p_W);
    for (int a = 0; a < 3; ++a) {
      const double f = std::floor(g[a]);
      if (!(f >= 0.0 && f < grid.size[a])) return false;
      c[a] = static_cast<int>(f);
    }
    return true;
  }

  void init() {
    const double h = config.voxel_size_m;
    tree = std::make_unique<octomap::OcTree>(h);
    tree->setProbHit(config.prob_hit);
    tree->setProbMiss(config.prob_miss);
    tree->setClampingThresMin(config.clamp_min);
    tree->setClampingThresMax(config.clamp_max);

    const Vec3 lo = config.workspace_W.min - Vec3::Constant(config.margin_m);
    const Vec3 hi = config.workspace_W.max + Vec3::Constant(config.margin_m);
    key_min = tree->coordToKey(octomap::point3d(lo.x(), lo.y(), lo.z()));
    const octomap::OcTreeKey key_max = tree->coordToKey(octomap::point3d(hi.x(), hi.y(), hi.z()));
    const octomap::point3d c0 = tree->keyToCoord(key_min);
    grid.voxel_size_m = h;
    grid.origin_W = Vec3(c0.x(), c0.y(), c0.z()) - Vec3::Constant(0.5 * h);
    for (int a = 0; a < 3; ++a) grid.size[a] = key_max[a] - key_min[a] + 1;
    map_box.min = grid.origin_W;
    map_box.max = grid.origin_W + grid.size.cast<double>() * h;

    const std::size_t n = static_cast<std::size_t>(grid.size.prod());
    state.assign(n, static_cast<std::uint8_t>(VoxelState::kUnknown));
    log_odds.assign(n, 0.0f);
    flags.assign(n, 0);
    hit_stamp.assign(n, 0);
    stamp = 0;
    frames = 0;
    clamp_min_log = static_cast<float>(octomap::logodds(config.clamp_min));
    clamp_max_log = static_cast<float>(octomap::logodds(config.clamp_max));

    // Region voxels: centres inside the workspace, above the table, under the height bound.
    const double top = config.region_max_height_m.value_or(config.workspace_W.max.z());
    Vec3 rlo = config.workspace_W.min, rhi = config.workspace_W.max;
    rlo.z() = std::max(rlo.z(), config.table_height_m);
    rhi.z() = std::min(rhi.z(), top);
    for (int a = 0; a < 3; ++a) {
      region_lo[a] =
          std::max(0, static_cast<int>(std::ceil((rlo[a] - grid.origin_W[a]) / h - 0.5)));
      region_hi[a] = std::min(grid.size[a] - 1,
                              static_cast<int>(std::floor((rhi[a] - grid.origin_W[a]) / h - 0.5)));
    }

    // Distance field over the map box grown by the clamp distance, so that outside it every
    // distance is at least the clamp.
    edt_pad = static_cast<int>(std::ceil(config.clearance_max_distance_m / h));
    edt_grid.voxel_size_m = h;
    edt_grid.origin_W = grid.origin_W - Vec3::Constant(edt_pad * h);
    edt_grid.size = grid.size + Eigen::Vector3i::Constant(2 * edt_pad);
    const int max_cells = static_cast<int>(config.clearance_max_distance_m / h) + 1;
    edt = std::make_unique<DynamicEDT3D>(max_cells * max_cells);
    edt->initializeEmpty(edt_grid.size.x(), edt_grid.size.y(), edt_grid.size.z(), true);
    last_clearance.reset();
    last_occlusion.reset();
    edt_occupied.assign(n, 0);
    edt_change_mark.assign(n, 0);
    edt_changes.clear();
    if (config.clearance_unknown_as_occupied) {
      // Every voxel starts unknown, hence an obstacle.
      for (std::size_t m = 0; m < n; ++m) {
        edt_change_mark[m] = 1;
        edt_changes.push_back(static_cast<int>(m));
      }
    }
  }

  IntegrationStats integrate(const hw::RgbdFrame& frame, const geometry::Pose& T_W_C);
  void setState(std::size_t n, const octomap::OcTreeNode* node) {
    const auto s_new = static_cast<std::uint8_t>(tree->isNodeOccupied(node) ? VoxelState::kOccupied
                                                                            : VoxelState::kFree);
    log_odds[n] = node->getLogOdds();
    if (s_new != state[n]) {
      state[n] = s_new;
      if (edt_change_mark[n] == 0) {
        edt_change_mark[n] = 1;
        edt_changes.push_back(static_cast<int>(n));
      }
    }
  }
  void updateDistanceField();
};

IntegrationStats WorldMap::Impl::integrate(const hw::RgbdFrame& frame,
                                           const geometry::Pose& T_W_C) {
  IntegrationStats stats;
  const auto& in = frame.intrinsics;
  const double h = grid.voxel_size_m;
  const double max_range = std::min(config.max_range_m, in.depth_max_m);
  const double min_depth = std::max(in.depth_min_m, 1e-6);
  const int stride = config.pixel_stride;
  ++stamp;
  if (stamp == 0) {  // wrapped: clear the stamps once every 4 billion frames
    std::fill(hit_stamp.begin(), hit_stamp.end(), 0);
    stamp = 1;
  }
  free_list.clear();
  hit_list.clear();
  if (scale_for.width_px != in.width_px || scale_for.height_px != in.height_px ||
      scale_for.fx_px != in.fx_px || scale_for.fy_px != in.fy_px || scale_for.cx_px != in.cx_px ||
      scale_for.cy_px != in.cy_px) {
    range_scale.resize(static_cast<std::size_t>(in.width_px) * in.height_px);
    for (int v = 0; v < in.height_px; ++v)
      for (int u = 0; u < in.width_px; ++u) {
        const double x = (u - in.cx_px) / in.fx_px, y = (v - in.cy_px) / in.fy_px;
        range_scale[static_cast<std::size_t>(v) * in.width_px + u] =
            static_cast<float>(std::sqrt(x * x + y * y + 1.0));
      }
    scale_for = in;
  }

  // 1. End points: the voxel of every valid pixel's surface point, once per frame.
  const geometry::Mat3 Rg = T_W_C.linear() / h;
  const Eigen::Vector3d a = gridCoord(T_W_C.translation());
  for (int v = 0; v < in.height_px; v += stride) {
    const double y = (v - in.cy_px) / in.fy_px;
    const float* row = frame.depth_m.data() + static_cast<std::size_t>(v) * in.width_px;
    for (int u = 0; u < in.width_px; u += stride) {
      const double d = row[u];
      if (!(d >= min_depth) || !std::isfinite(d)) {
        ++stats.pixels_invalid;
        continue;
      }
      const double x = (u - in.cx_px) / in.fx_px;
      if (d * range_scale[static_cast<std::size_t>(v) * in.width_px + u] > max_range) {
        ++stats.pixels_max_range;
        continue;
      }
      ++stats.pixels_used;
      const Eigen::Vector3d b = a + Rg * Eigen::Vector3d(x * d, y * d, d);
      const Eigen::Vector3d f = b.array().floor();
      if (!(f.x() >= 0 && f.y() >= 0 && f.z() >= 0 && f.x() < grid.size.x() &&
            f.y() < grid.size.y() && f.z() < grid.size.z()))
        continue;
      const std::size_t n =
          flat(static_cast<int>(f.x()), static_cast<int>(f.y()), static_cast<int>(f.z()));
      if (hit_stamp[n] == stamp) continue;
      hit_stamp[n] = stamp;
      hit_list.push_back(static_cast<int>(n));
    }
  }
  stats.endpoint_voxels = static_cast<int>(hit_list.size());

  // 2. Free space and shadows, projectively: each voxel centre is looked up in the depth image
  //    along its own pixel ray. In front of the measured surface (or within the range limit of
  //    a max-range pixel): free, as a ray to that surface would have crossed it. Behind it by
  //    more than half a voxel diagonal: shadowed (region voxels only). Blocks of 8^3 keep the
  //    tree updates local.
  const geometry::Pose T_C_W = T_W_C.inverse(Eigen::Isometry);
  const Vec3 step_x = T_C_W.linear().col(0) * h;
  const double free_margin = 0.0;
  const double shadow_margin = 0.5 * std::sqrt(3.0) * h;
  const int W = in.width_px, H = in.height_px;
  auto pixelDepth = [&](double uf, double vf, double& scale) -> double {
    long ui = std::lround(uf), vi = std::lround(vf);
    if (stride > 1) {
      ui = std::lround(uf / stride) * stride;
      vi = std::lround(vf / stride) * stride;
    }
    if (ui < 0 || vi < 0 || ui >= W || vi >= H) return -1.0;
    const std::size_t p = static_cast<std::size_t>(vi) * W + ui;
    const double d = frame.depth_m[p];
    if (!(d >= min_depth) || !std::isfinite(d)) return -1.0;
    scale = range_scale[p];
    return d;
  };
  // Blocks entirely outside the view (a half-space of the frustum, with the block's bounding
  // sphere) are skipped.
  const auto view = belief::Frustum::fromIntrinsics(in, max_range);  // none: cull nothing
  constexpr int kBlock = 8;
  const double block_radius = 0.5 * std::sqrt(3.0) * kBlock * h;
  for (int bk = 0; bk < grid.size.z(); bk += kBlock)
    for (int bj = 0; bj < grid.size.y(); bj += kBlock)
      for (int bi = 0; bi < grid.size.x(); bi += kBlock) {
        const Vec3 block_origin = Eigen::Vector3d(bi, bj, bk) * h;
        const Vec3 block_center_C =
            T_C_W * (grid.origin_W + block_origin + Vec3::Constant(0.5 * kBlock * h));
        if (view && belief::frustumSignedDistance<double>(*view, block_center_C) > block_radius)
          continue;
        for (int k = bk; k < std::min(bk + kBlock, grid.size.z()); ++k)
          for (int j = bj; j < std::min(bj + kBlock, grid.size.y()); ++j) {
            Vec3 p_C = T_C_W * grid.center(bi, j, k);
            std::size_t n = flat(bi, j, k);
            const int i_end = std::min(bi + kBlock, grid.size.x());
            const bool region_row = k >= region_lo.z() && k <= region_hi.z() &&
                                    j >= region_lo.y() && j <= region_hi.y();
            for (int i = bi; i < i_end; ++i, ++n, p_C += step_x) {
              const double z = p_C.z();
              if (z <= min_depth) continue;
              double scale = 1.0;
              const double d = pixelDepth(in.fx_px * p_C.x() / z + in.cx_px,
                                          in.fy_px * p_C.y() / z + in.cy_px, scale);
              if (d < 0.0) continue;
              bool free = false;
              if (d * scale > max_range) {
                free = p_C.norm() < max_range - free_margin;
              } else if (z < d - free_margin) {
                free = true;
              } else if (z > d + shadow_margin && region_row && i >= region_lo.x() &&
                         i <= region_hi.x() && (flags[n] & kShadowed) == 0) {
                flags[n] |= kShadowed;
                ++stats.voxels_shadowed_new;
              }
              if (free && hit_stamp[n] != stamp) free_list.push_back(static_cast<int>(n));
            }
          }
      }
  stats.free_voxels = static_cast<int>(free_list.size());

  // 3. Apply to the tree, skipping voxels already clamped in the update's direction (the
  //    tree would not change them either).
  for (int n : free_list) {
    if (state[n] != static_cast<std::uint8_t>(VoxelState::kUnknown) && log_odds[n] <= clamp_min_log)
      continue;
    setState(n, tree->updateNode(keyOf(unflat(n)), false, true));
    ++stats.tree_updates;
  }
  for (int n : hit_list) {
    if (state[n] != static_cast<std::uint8_t>(VoxelState::kUnknown) && log_odds[n] >= clamp_max_log)
      continue;
    setState(n, tree->updateNode(keyOf(unflat(n)), true, true));
    ++stats.tree_updates;
  }
  ++frames;
  last_occlusion.reset();
  if (!edt_changes.empty()) last_clearance.reset();
  return stats;
}

void WorldMap::Impl::updateDistanceField() {
  for (int n : edt_changes) {
    edt_change_mark[n] = 0;
    const auto s = static_cast<VoxelState>(state[n]);
    const std::uint8_t occ = s == VoxelState::kOccupied ||
                             (config.clearance_unknown_as_occupied && s == VoxelState::kUnknown);
    if (occ == edt_occupied[n]) continue;
    edt_occupied[n] = occ;
    const Eigen::Vector3i c =
        unflat(static_cast<std::size_t>(n)) + Eigen::Vector3i::Constant(edt_pad);
    if (occ != 0)
      edt->occupyCell(c.x(), c.y(), c.z());
    else
      edt->clearCell(c.x(), c.y(), c.z());
  }
  edt_changes.clear();
  edt->update(true);
}

Expected<WorldMap> WorldMap::create(const MapConfig& config) {
  if (auto ok = config.validate(); !ok) return std::unexpected(ok.error());
  auto impl = std::make_unique<Impl>();
  impl->config = config;
  impl->init();
  return WorldMap(std::move(impl));
}

WorldMap::WorldMap(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
WorldMap::WorldMap(WorldMap&&) noexcept = default;
WorldMap& WorldMap::operator=(WorldMap&&) noexcept = default;
WorldMap::~WorldMap() = default;

Expected<IntegrationStats> WorldMap::integrate(const hw::RgbdFrame& frame,
                                               const geometry::Pose& T_W_C) {
  if (auto ok = validateFrame(frame, T_W_C); !ok) return std::unexpected(ok.error());
  return impl_->integrate(frame, T_W_C);
}

void WorldMap::reset() { impl_->init(); }

VoxelState WorldMap::state(const Vec3& p_W) const {
  Eigen::Vector3i c;
  if (!impl_->cellOf(p_W, c)) return VoxelState::kUnknown;
  return static_cast<VoxelState>(impl_->state[impl_->flat(c)]);
}

bool WorldMap::shadowed(const Vec3& p_W) const {
  Eigen::Vector3i c;
  if (!impl_->cellOf(p_W, c)) return false;
  return (impl_->flags[impl_->flat(c)] & kShadowed) != 0;
}

const GridInfo& WorldMap::grid() const { return impl_->grid; }
const MapConfig& WorldMap::config() const { return impl_->config; }
int WorldMap::framesIntegrated() const { return impl_->frames; }

WorldMap::Counts WorldMap::counts() const {
  Counts c;
  for (std::uint8_t s : impl_->state) {
    switch (static_cast<VoxelState>(s)) {
      case VoxelState::kUnknown:
        ++c.unknown;
        break;
      case VoxelState::kFree:
        ++c.free;
        break;
      case VoxelState::kOccupied:
        ++c.occupied;
        break;
    }
  }
  return c;
}

std::size_t WorldMap::treeLeafCount() const { return impl_->tree->getNumLeafNodes(); }

RegionSet WorldMap::extractRegions(const RegionOptions& options, const std::optional<Vec3>& tag_p_W,
                                   const geometry::Mat3& tag_Sigma_p) const {
  const Impl& m = *impl_;
  const double h = m.grid.voxel_size_m;
  RegionSet out;

  // Occluded voxels: unknown and shadowed, inside the region box.
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3i> cells;
  for (int k = m.region_lo.z(); k <= m.region_hi.z(); ++k)
    for (int j = m.region_lo.y(); j <= m.region_hi.y(); ++j) {
      std::size_t n = m.flat(m.region_lo.x(), j, k);
      for (int i = m.region_lo.x(); i <= m.region_hi.x(); ++i, ++n) {
        if (m.state[n] != static_cast<std::uint8_t>(VoxelState::kUnknown)) continue;
        if ((m.flags[n] & kShadowed) == 0) continue;
        points.push_back(m.grid.center(i, j, k).cast<float>());
        cells.emplace_back(i, j, k);
      }
    }
  out.occluded_voxels = static_cast<int>(points.size());

  const auto clusters =
      options.method == ClusterMethod::kPclEuclidean
          ? detail::euclideanClusters(points, options.cluster_tolerance_voxels * h, 1)
          : detail::voxelClusters(cells, m.grid.size, options.cluster_tolerance_voxels, 1);
  out.clusters = static_cast<int>(clusters.size());

  // The tag's cluster: the one with a voxel centre nearest p_W, within the tolerance.
  int tag_cluster = -1;
  if (tag_p_W) {
    double best = options.tag_tolerance_m + 0.5 * std::sqrt(3.0) * h;
    const Eigen::Vector3f p = tag_p_W->cast<float>();
    for (std::size_t c = 0; c < clusters.size(); ++c)
      for (int idx : clusters[c]) {
        const double dist = (points[idx] - p).norm();
        if (dist < best) {
          best = dist;
          tag_cluster = static_cast<int>(c);
        }
      }
  }

  auto fit = [&](const std::vector<int>& idx) {
    belief::GaussianRegion r;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int i : idx) sum += points[i].cast<double>();
    r.mean_W = sum / static_cast<double>(idx.size());
    geometry::Mat3 cov = geometry::Mat3::Zero();
    for (int i : idx) {
      const Eigen::Vector3d d = points[i].cast<double>() - r.mean_W;
      cov += d * d.transpose();
    }
    cov /= static_cast<double>(idx.size());
    cov += geometry::Mat3::Identity() * (h * h / 12.0);  // each voxel's own extent
    r.Sigma = cov;
    r.voxel_count = static_cast<int>(idx.size());
    r.volume_m3 = r.voxel_count * h * h * h;
    r.source = belief::RegionSource::kCluster;
    return r;
  };

  if (tag_p_W) {
    if (tag_cluster >= 0) {
      auto r = fit(clusters[tag_cluster]);
      r.contains_tag = true;
      out.regions.push_back(r);
    } else {
      belief::GaussianRegion r;
      r.mean_W = *tag_p_W;
      r.Sigma = 0.5 * (tag_Sigma_p + tag_Sigma_p.transpose());
      r.source = belief::RegionSource::kTagPrior;
      r.contains_tag = true;
      out.regions.push_back(r);
    }
  }
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    if (static_cast<int>(c) == tag_cluster) continue;
    if (static_cast<int>(clusters[c].size()) < options.min_region_voxels) break;  // sorted
    if (static_cast<int>(out.regions.size()) >= options.max_regions) break;
    out.regions.push_back(fit(clusters[c]));
  }

  // Frontiers: free region voxels with an unknown face neighbour in the region box, merged
  // into cells of frontier_cell_m.
  const int merge = std::max(1, static_cast<int>(std::lround(options.frontier_cell_m / h)));
  std::map<std::tuple<int, int, int>, std::pair<Eigen::Vector3d, int>> buckets;
  const auto unknownAt = [&](int i, int j, int k) {
    if (i < m.region_lo.x() || j < m.region_lo.y() || k < m.region_lo.z() || i > m.region_hi.x() ||
        j > m.region_hi.y() || k > m.region_hi.z())
      return false;
    return m.state[m.flat(i, j, k)] == static_cast<std::uint8_t>(VoxelState::kUnknown);
  };
  for (int k = m.region_lo.z(); k <= m.region_hi.z(); ++k)
    for (int j = m.region_lo.y(); j <= m.region_hi.y(); ++j)
      for (int i = m.region_lo.x(); i <= m.region_hi.x(); ++i) {
        if (m.state[m.flat(i, j, k)] != static_cast<std::uint8_t>(VoxelState::kFree)) continue;
        if (!(unknownAt(i - 1, j, k) || unknownAt(i + 1, j, k) || unknownAt(i, j - 1, k) ||
              unknownAt(i, j + 1, k) || unknownAt(i, j, k - 1) || unknownAt(i, j, k + 1)))
          continue;
        auto& b = buckets[{i / merge, j / merge, k / merge}];
        if (b.second == 0) b.first.setZero();
        b.first += m.grid.center(i, j, k);
        ++b.second;
      }
  out.frontiers_W.reserve(buckets.size());
  for (const auto& [key, b] : buckets) out.frontiers_W.push_back(b.first / b.second);
  return out;
}

double WorldMap::visibleFraction(const Vec3& p_W, const Vec3& box_size_m) const {
  const Impl& m = *impl_;
  const double h = m.grid.voxel_size_m;
  const Vec3 lo = p_W - 0.5 * box_size_m, hi = p_W + 0.5 * box_size_m;
  Eigen::Vector3i ilo, ihi;
  for (int a = 0; a < 3; ++a) {
    ilo[a] = static_cast<int>(std::ceil((lo[a] - m.grid.origin_W[a]) / h - 0.5));
    ihi[a] = static_cast<int>(std::floor((hi[a] - m.grid.origin_W[a]) / h - 0.5));
    if (ihi[a] < ilo[a]) return 0.0;
  }
  std::int64_t total = 0, seen = 0;
  for (int k = ilo.z(); k <= ihi.z(); ++k)
    for (int j = ilo.y(); j <= ihi.y(); ++j)
      for (int i = ilo.x(); i <= ihi.x(); ++i) {
        ++total;
        if (i < 0 || j < 0 || k < 0 || i >= m.grid.size.x() || j >= m.grid.size.y() ||
            k >= m.grid.size.z())
          continue;
        if (m.state[m.flat(i, j, k)] != static_cast<std::uint8_t>(VoxelState::kUnknown)) ++seen;
      }
  return total == 0 ? 0.0 : static_cast<double>(seen) / static_cast<double>(total);
}

std::shared_ptr<const belief::ClearanceQuery> WorldMap::clearance() {
  Impl& m = *impl_;
  if (m.last_clearance && m.edt_changes.empty()) return m.last_clearance;
  m.updateDistanceField();
  const GridInfo& g = m.edt_grid;
  std::vector<detail::FrozenDistanceField::Cell> cells(static_cast<std::size_t>(g.size.prod()));
  const double h = g.voxel_size_m;
  const float max_d = static_cast<float>(m.config.clearance_max_distance_m);
  std::size_t n = 0;
  for (int k = 0; k < g.size.z(); ++k)
    for (int j = 0; j < g.size.y(); ++j)
      for (int i = 0; i < g.size.x(); ++i, ++n) {
        auto& cell = cells[n];
        const float dist = static_cast<float>(m.edt->getDistance(i, j, k) * h);
        cell.distance_m = std::min(dist, max_d);
        if (dist >= max_d) continue;
        const IntPoint3D o = m.edt->getClosestObstacle(i, j, k);
        if (o.x == DynamicEDT3D::invalidObstData) continue;
        cell.obstacle[0] = static_cast<std::int16_t>(o.x);
        cell.obstacle[1] = static_cast<std::int16_t>(o.y);
        cell.obstacle[2] = static_cast<std::int16_t>(o.z);
      }
  m.last_clearance = std::make_shared<detail::FrozenDistanceField>(
      g, std::move(cells), m.config.clearance_max_distance_m, m.map_box);
  return m.last_clearance;
}

std::shared_ptr<const belief::OcclusionQuery> WorldMap::occlusion() const {
  Impl& m = *impl_;
  if (m.last_occlusion) return m.last_occlusion;
  std::vector<std::uint8_t> occupied(m.state.size());
  for (std::size_t n = 0; n < m.state.size(); ++n)
    occupied[n] = m.state[n] == static_cast<std::uint8_t>(VoxelState::kOccupied) ? 1 : 0;
  m.last_occlusion = std::make_shared<detail::FrozenOccupancy>(m.grid, std::move(occupied));
  return m.last_occlusion;
}

}  // namespace rfgrasp::mapping
