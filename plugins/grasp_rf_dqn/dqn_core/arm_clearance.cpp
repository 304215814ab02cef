#include "plugins/grasp_rf_dqn/dqn_core/arm_clearance.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/geometry/top_down.hpp"

namespace rfgrasp::dqn {

using geometry::Pose;
using geometry::Vec3;

bool sphereHitsHeightmap(const vision::Heightmaps& maps, const Vec3& center_W, double radius_m) {
  const double res = maps.resolution_m;
  const Vec3 c = center_W - maps.origin_W;  // z: above the table
  const int c0 = std::max(0, static_cast<int>(std::floor((c.x() - radius_m) / res)));
  const int c1 = std::min(maps.width_px - 1, static_cast<int>(std::floor((c.x() + radius_m) / res)));
  const int r0 = std::max(0, static_cast<int>(std::floor((c.y() - radius_m) / res)));
  const int r1 = std::min(maps.height_px - 1, static_cast<int>(std::floor((c.y() + radius_m) / res)));
  const double r2 = radius_m * radius_m;
  for (int r = r0; r <= r1; ++r) {
    // The cell's point nearest the centre decides whether it lies under the sphere.
    const double y = std::clamp(c.y(), r * res, (r + 1) * res) - c.y();
    for (int col = c0; col <= c1; ++col) {
      const double x = std::clamp(c.x(), col * res, (col + 1) * res) - c.x();
      const double d2 = x * x + y * y;
      if (d2 >= r2) continue;
      // The column of the cell rises into the sphere when it reaches its lowest point there.
      if (maps.height_m[maps.index(r, col)] >= c.z() - std::sqrt(r2 - d2)) return true;
    }
  }
  return false;
}

ArmClearance::ArmClearance(const robot::RobotModel& robot, const vision::Heightmaps& maps,
                           ArmCheckOptions options)
    : robot_(robot), maps_(maps), options_(std::move(options)) {
  for (float h : maps.height_m) top_m_ = std::max(top_m_, static_cast<double>(h));
}

Expected<void> ArmClearance::check(const plugin::GraspDecision& grasp) const {
  const int steps =
      std::max(0, static_cast<int>(std::floor(options_.column_height_m / options_.step_m + 1e-9)));
  // From the top of the column down, each IK solution seeded by the one above it.
  JointVector q = options_.seed_q;
  const Pose at = geometry::graspPose(grasp.p_W, grasp.yaw_rad, {grasp.tilt_rad, grasp.pitch_rad});
  for (int k = steps; k >= 0; --k) {
    const double dz = k * options_.step_m;
    const Pose T = geometry::backAlongTool(at, dz);
    auto next = robot_.inverseKinematicsNearest(T, q);
    if (!next) {
      return fail(ErrorCode::kUnreachable,
                  fmt::format("the arm cannot reach the grasp's column {:.2f} m above it: {}", dz,
                              next.error().message));
    }
    q = *next;
    for (const robot::PlacedSphere& s : robot_.placedSpheres(q)) {
      const double R = s.radius_m + options_.margin_m;
      if (s.center_W.z() - maps_.origin_W.z() - R > top_m_) continue;
      if (std::find(options_.skip_links.begin(), options_.skip_links.end(), s.link) !=
          options_.skip_links.end()) {
        continue;
      }
      if (sphereHitsHeightmap(maps_, s.center_W, R)) {
        return fail(ErrorCode::kUnreachable,
                    fmt::format("the arm's {} would meet what the camera sees with the tcp "
                                "{:.2f} m above the grasp at ({:.3f}, {:.3f}, {:.3f})",
                                s.link, dz, grasp.p_W.x(), grasp.p_W.y(), grasp.p_W.z()));
      }
    }
  }
  return {};
}

}  // namespace rfgrasp::dqn
