#include "core/mapping/world_snapshot.hpp"

#include <algorithm>

namespace rfgrasp::mapping {

Expected<belief::WorldSnapshot> makeWorldSnapshot(WorldMap& map, const SnapshotInputs& in) {
  if (!in.q.allFinite())
    return fail(ErrorCode::kInvalidArgument, "world snapshot: joint state q is not finite");
  if (!in.T_W_C.matrix().allFinite())
    return fail(ErrorCode::kInvalidArgument, "world snapshot: camera pose T_W_C is not finite");
  if (in.tag.seen && (!in.tag.p_W.allFinite() || !in.tag.Sigma_p.allFinite()))
    return fail(ErrorCode::kInvalidArgument,
                "world snapshot: the tag estimate (p_W, Sigma_p) is not finite");
  belief::WorldSnapshot s;
  s.q = in.q;
  s.T_W_C = in.T_W_C;
  s.tag = in.tag;
  s.intrinsics = in.intrinsics;
  const MapConfig& cfg = map.config();
  s.camera_far_m = std::min(cfg.max_range_m, in.intrinsics.depth_max_m);
  s.workspace_W = cfg.workspace_W;
  s.table_height_m = cfg.table_height_m;
  s.voxel_size_m = cfg.voxel_size_m;
  std::optional<geometry::Vec3> tag_p;
  if (in.tag.seen) tag_p = in.tag.p_W;
  RegionSet rs = map.extractRegions(in.regions, tag_p, in.tag.Sigma_p);
  s.regions = std::move(rs.regions);
  s.frontiers_W = std::move(rs.frontiers_W);
  s.tag_visible_fraction = in.tag.seen ? map.visibleFraction(in.tag.p_W, in.visibility_box_m) : 0.0;
  s.clearance = map.clearance();
  s.occlusion = map.occlusion();
  return s;
}

}  // namespace rfgrasp::mapping
