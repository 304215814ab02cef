#include "core/belief/world_snapshot.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace rfgrasp::belief {

namespace {

bool symmetricPositive(const geometry::Mat3& S) {
  if (!S.allFinite()) return false;
  if ((S - S.transpose()).cwiseAbs().maxCoeff() > 1e-9 * std::max(1.0, S.cwiseAbs().maxCoeff()))
    return false;
  return S.ldlt().info() == Eigen::Success && (S.ldlt().vectorD().array() > 0.0).all();
}

}  // namespace

Expected<void> WorldSnapshot::validate() const {
  if (!clearance) return fail(ErrorCode::kInvalidArgument, "world snapshot has no clearance query");
  if (!occlusion) return fail(ErrorCode::kInvalidArgument, "world snapshot has no occlusion query");
  if (!q.allFinite()) return fail(ErrorCode::kInvalidArgument, "world snapshot: q is not finite");
  if (!T_W_C.matrix().allFinite())
    return fail(ErrorCode::kInvalidArgument, "world snapshot: T_W_C is not finite");
  if (!workspace_W.valid())
    return fail(ErrorCode::kInvalidArgument, "world snapshot: workspace bounds are empty");
  if (!(voxel_size_m > 0.0))
    return fail(ErrorCode::kInvalidArgument, "world snapshot: voxel_size_m must be > 0");
  if (!(tag_visible_fraction >= 0.0 && tag_visible_fraction <= 1.0))
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("world snapshot: tag_visible_fraction {} is outside [0, 1]",
                            tag_visible_fraction));
  if (tag.seen) {
    if (!tag.p_W.allFinite() || !symmetricPositive(tag.Sigma_p))
      return fail(ErrorCode::kInvalidArgument,
                  "world snapshot: the tag estimate needs a finite p_W and an SPD Sigma_p");
    if (regions.empty() || !regions.front().contains_tag)
      return fail(ErrorCode::kInvalidArgument,
                  "world snapshot: with a seen tag, regions[0] must be the tag's region");
  }
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const auto& r = regions[i];
    if (!r.mean_W.allFinite() || !symmetricPositive(r.Sigma))
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("world snapshot: region {} needs a finite mean and an SPD "
                              "covariance",
                              i + 1));
    if (r.voxel_count < 0)
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("world snapshot: region {} has a negative voxel count", i + 1));
  }
  for (const auto& f : frontiers_W)
    if (!f.allFinite())
      return fail(ErrorCode::kInvalidArgument, "world snapshot: a frontier point is not finite");
  return {};
}

}  // namespace rfgrasp::belief
