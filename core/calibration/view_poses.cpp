#include "core/calibration/view_poses.hpp"

#include <cmath>
#include <string>

namespace rfgrasp::calibration {

using geometry::Pose;
using geometry::Vec3;

std::vector<Pose> handEyeCameraPoses(const CharucoBoardSpec& spec, const Pose& T_W_T,
                                     const ViewPoseOptions& options) {
  const Vec3 center_T = boardCenter_T(spec);
  std::vector<Pose> poses;
  const int n = std::max(options.count, 0);
  for (int k = 0; k < n; ++k) {
    // View 0 straight on; the others on a ring of tilt directions, every other one less tilted
    // so that consecutive motions differ in angle as well as axis.
    const double phi = 2.0 * geometry::kPi * (k - 1) / std::max(n - 1, 1);
    const double tilt = k == 0 ? 0.0 : (k % 2 == 1 ? 1.0 : 0.6) * options.max_tilt_rad;
    const double roll = static_cast<double>((k + 1) % 3 - 1) * options.max_roll_rad;
    const Eigen::Matrix3d R_tilt = (Eigen::AngleAxisd(tilt * std::cos(phi), Vec3::UnitX()) *
                                    Eigen::AngleAxisd(tilt * std::sin(phi), Vec3::UnitY()))
                                       .toRotationMatrix();
    // Straight on, the optical frame is the board frame's orientation (z into the board).
    Pose T_T_C = Pose::Identity();
    T_T_C.linear() = R_tilt * Eigen::AngleAxisd(roll, Vec3::UnitZ()).toRotationMatrix();
    T_T_C.translation() = center_T - options.distance_m * (R_tilt * Vec3::UnitZ());
    poses.push_back(T_W_T * T_T_C);
  }
  return poses;
}

Expected<HandEyeViewPlan> handEyeViews(const robot::RobotModel& model, const CharucoBoardSpec& spec,
                                       const Pose& T_W_T, const JointVector& seed,
                                       const ViewPoseOptions& options) {
  if (auto ok = validateBoardSpec(spec); !ok) return std::unexpected(ok.error());
  if (options.count < 3 || !(options.distance_m > 0.0)) {
    return fail(ErrorCode::kInvalidArgument,
                "hand-eye views: count must be at least 3 and distance_m positive (got " +
                    std::to_string(options.count) + " views at " +
                    std::to_string(options.distance_m) + " m)");
  }
  // The model's nearest-solution IK works on the tcp; the same flange pose through T_F_E.
  const Pose T_C_E = model.flangeToCamera().inverse() * model.flangeToTcp();
  HandEyeViewPlan plan;
  JointVector previous = seed;
  for (const Pose& T_W_C : handEyeCameraPoses(spec, T_W_T, options)) {
    auto q = model.inverseKinematicsNearest(T_W_C * T_C_E, previous);
    if (!q) {
      ++plan.unreachable;
      continue;
    }
    plan.views.push_back({T_W_C, *q});
    previous = *q;
  }
  if (plan.views.size() < 3) {
    return fail(ErrorCode::kUnreachable,
                "only " + std::to_string(plan.views.size()) + " of " +
                    std::to_string(options.count) +
                    " hand-eye views are reachable; place the board closer to the arm, or "
                    "reduce distance_m or max_tilt_rad");
  }
  return plan;
}

}  // namespace rfgrasp::calibration
