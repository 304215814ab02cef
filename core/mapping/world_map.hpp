#pragma once
// The world model the servoing planner reasons over (paper §IV; Kahn et al., ICRA 2015):
// RGB-D frames integrated into an OctoMap occupancy tree over the workspace, occluded regions
// (unknown space shadowed by observed surfaces, clustered and fitted as 3-D Gaussians),
// frontiers, the visible fraction around the tag (paper Eq. 2) and a distance field for
// clearance (dynamicEDT3D). OctoMap, dynamicEDT3D and PCL stay inside the .cpp files.
//
// Integration (one frame, pose T_W_C). Surface voxels: the voxel of every valid pixel's 3-D
// point, each once per frame, updated occupied. Free voxels: every voxel of the map box (the
// workspace grown by `margin_m`) whose centre, projected into the depth image, lies in front
// of the depth its pixel measured (or, for a pixel beyond the range limit, closer than the
// limit): the voxels the pixel rays crossed, found by projection rather
// than by casting rays (the cure for insertPointCloud's cost: a voxel is visited once, not once
// per ray). Surface voxels win over free ones within a frame. Each voxel is applied to the
// OctoMap tree once per frame with OctoMap's sensor model, skipping voxels already clamped in
// that direction. Pixels with depth 0, NaN or below the camera's minimum are not used at all;
// pixels beyond the range limit clear free space up to the limit and mark nothing occupied.
// A dense mirror of the voxel states (and log-odds) backs the region, visibility and distance
// queries.
//
// Occluded regions. A workspace voxel is *shadowed* once some frame saw a surface in front of
// it: its centre projects into that frame's image onto a valid pixel whose depth is more than
// half a voxel diagonal shorter than the centre's. Occluded voxels are the voxels of the
// workspace, with centres above the table and below `region_max_height_m`, that are unknown and
// shadowed, i.e. unknown space behind observed surfaces (object interiors included), as opposed
// to space no camera has looked at. They are clustered by Euclidean clustering (tolerance
// 1.5 voxels: face and edge neighbours; PCL's EuclideanClusterExtraction or the equivalent
// union-find over the grid, see ClusterMethod) and each cluster of at least
// `min_region_voxels` is fitted with a Gaussian (mean and covariance of the voxel centres, plus
// each voxel's own spread h²/12 per axis).

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "core/belief/clearance_query.hpp"
#include "core/belief/gaussian_region.hpp"
#include "core/belief/occlusion_query.hpp"
#include "core/common/error.hpp"
#include "core/geometry/pose.hpp"
#include "core/hw/types.hpp"

namespace rfgrasp::mapping {

struct MapConfig {
  double voxel_size_m = 0.01;
  /// The workspace: regions, frontiers and visibility are computed inside it.
  geometry::Aabb workspace_W{{0.25, -0.6, 0.0}, {1.05, 0.6, 0.4}};
  double table_height_m = 0.0;
  /// Occluded voxels must have their centre at or below this height (the workspace top when
  /// not set).
  std::optional<double> region_max_height_m;
  /// The map box (what is integrated) is the workspace grown by this on every side, so that the
  /// table surface and objects at the workspace's edge are mapped.
  double margin_m = 0.03;
  /// Euclidean range limit of a depth ray (also capped by the camera's own maximum depth).
  double max_range_m = 1.5;
  /// Use one pixel in `pixel_stride` along each image axis (1 = every pixel).
  int pixel_stride = 1;
  /// OctoMap sensor model.
  double prob_hit = 0.7;
  double prob_miss = 0.4;
  double clamp_min = 0.12;
  double clamp_max = 0.97;
  /// Distance field: distances are exact up to this and clamped beyond it.
  double clearance_max_distance_m = 0.15;
  /// Count unknown voxels as obstacles in the distance field (conservative clearance).
  bool clearance_unknown_as_occupied = false;

  [[nodiscard]] Expected<void> validate() const;
};

enum class VoxelState : std::uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };

/// The dense voxel grid the map is mirrored on: voxel (i, j, k) spans
/// [origin_W + (i, j, k) h, origin_W + (i + 1, j + 1, k + 1) h), aligned with OctoMap's keys.
struct GridInfo {
  geometry::Vec3 origin_W = geometry::Vec3::Zero();
  double voxel_size_m = 0.01;
  Eigen::Vector3i size = Eigen::Vector3i::Zero();

  [[nodiscard]] geometry::Vec3 center(int i, int j, int k) const {
    return origin_W + (Eigen::Vector3d(i, j, k).array() + 0.5).matrix() * voxel_size_m;
  }
};

/// What one integrate() call did.
struct IntegrationStats {
  int pixels_used = 0;          ///< pixels with a surface within range (after the stride)
  int pixels_invalid = 0;       ///< depth 0, NaN or below the minimum
  int pixels_max_range = 0;     ///< beyond the range limit (free space only)
  int endpoint_voxels = 0;      ///< distinct voxels holding surface points (updated occupied)
  int free_voxels = 0;          ///< voxels observed free by this frame
  int tree_updates = 0;         ///< OctoMap node updates (clamped voxels are skipped)
  int voxels_shadowed_new = 0;  ///< workspace voxels first found behind a surface by this frame
};

/// How occluded voxels are clustered; both give the same clusters (tested).
enum class ClusterMethod {
  kVoxelGrid,     ///< union-find over the voxel grid's neighbours within the tolerance (fast)
  kPclEuclidean,  ///< PCL EuclideanClusterExtraction on the voxel centres (kd-tree)
};

struct RegionOptions {
  ClusterMethod method = ClusterMethod::kVoxelGrid;
  int min_region_voxels = 30;  ///< smaller clusters are dropped (speckle at view edges)
  int max_regions = 16;        ///< the largest are kept (region 1 always)
  double cluster_tolerance_voxels = 1.5;
  /// A cluster is the tag's when one of its voxel centres is within this of p_W.
  double tag_tolerance_m = 0.02;
  /// Frontier voxels are merged into cells of this size (their mean is reported).
  double frontier_cell_m = 0.03;
};

/// Occluded regions and frontiers at one moment.
struct RegionSet {
  /// With a tag: regions[0] is region 1 (the cluster holding p_W, or a kTagPrior Gaussian at p_W
  /// with Σ_p); the others follow by decreasing voxel count.
  std::vector<belief::GaussianRegion> regions;
  std::vector<geometry::Vec3> frontiers_W;
  int occluded_voxels = 0;  ///< candidates before clustering
  int clusters = 0;         ///< clusters found (before min size and max count)
};

class WorldMap {
 public:
  static Expected<WorldMap> create(const MapConfig& config);

  WorldMap(WorldMap&&) noexcept;
  WorldMap& operator=(WorldMap&&) noexcept;
  ~WorldMap();

  /// Integrates one depth frame taken from T_W_C (camera optical frame: z forward, x right, y
  /// down). Errors (kInvalidArgument, nothing integrated): intrinsics that cannot work, a depth
  /// or colour buffer of the wrong size, a pose that is not finite or not rigid.
  Expected<IntegrationStats> integrate(const hw::RgbdFrame& frame, const geometry::Pose& T_W_C);
  /// Same with the pose the frame carries.
  Expected<IntegrationStats> integrate(const hw::RgbdFrame& frame) {
    return integrate(frame, frame.T_W_C);
  }

  /// Forgets everything observed.
  void reset();

  /// State of the voxel holding p_W; kUnknown outside the map box.
  [[nodiscard]] VoxelState state(const geometry::Vec3& p_W) const;
  [[nodiscard]] bool shadowed(const geometry::Vec3& p_W) const;
  [[nodiscard]] const GridInfo& grid() const;
  [[nodiscard]] const MapConfig& config() const;
  [[nodiscard]] int framesIntegrated() const;

  /// Occluded regions and frontiers; when `tag_p_W` is given, region 1 is the tag's (see
  /// RegionSet), with `tag_Sigma_p` as the prior's covariance when no cluster holds p_W.
  [[nodiscard]] RegionSet extractRegions(
      const RegionOptions& options = {}, const std::optional<geometry::Vec3>& tag_p_W = {},
      const geometry::Mat3& tag_Sigma_p = geometry::Mat3::Identity() * 1e-4) const;

  /// Paper Eq. 2's Σ F(v) / |ν(p)|: the fraction of the voxels whose centres lie in the box of
  /// `box_size_m` centred at p_W that are known (free or occupied). Voxels outside the map box
  /// count as unseen.
  [[nodiscard]] double visibleFraction(
      const geometry::Vec3& p_W,
      const geometry::Vec3& box_size_m = geometry::Vec3(0.05, 0.05, 0.10)) const;

  /// A frozen copy of the distance field as of now (updating it first): distances to the
  /// nearest occupied voxel over the map box grown by clearance_max_distance_m. Unaffected by
  /// later integrations. While no voxel's occupancy has changed, the same copy is returned.
  [[nodiscard]] std::shared_ptr<const belief::ClearanceQuery> clearance();
  /// A frozen copy of the occupied voxels for ray queries (belief::OcclusionQuery); the same
  /// copy until the next integration. (Not safe to call concurrently with integrate().)
  [[nodiscard]] std::shared_ptr<const belief::OcclusionQuery> occlusion() const;

  /// Voxel counts by state over the map box (for diagnostics and benchmarks).
  struct Counts {
    std::int64_t unknown = 0, free = 0, occupied = 0;
  };
  [[nodiscard]] Counts counts() const;
  /// Leaf nodes of the OctoMap tree (the tree itself is internal).
  [[nodiscard]] std::size_t treeLeafCount() const;

 private:
  struct Impl;
  explicit WorldMap(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rfgrasp::mapping
