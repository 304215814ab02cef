#include "core/geometry/top_down.hpp"

#include <algorithm>
#include <cmath>

namespace rfgrasp::geometry {

Pose topDownPose(const Vec3& p_W, double yaw_rad) {
  Pose T = Pose::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()) * Eigen::AngleAxisd(kPi, Vec3::UnitX()))
                   .toRotationMatrix();
  T.translation() = p_W;
  return T;
}

double leanAngle(const Lean& lean) {
  // The tool's z axis turned by Ry(tilt) Rx(pitch) has cos(tilt) cos(pitch) along the old one.
  return std::acos(std::clamp(std::cos(lean.tilt_rad) * std::cos(lean.pitch_rad), -1.0, 1.0));
}

Pose graspPose(const Vec3& p_W, double yaw_rad, const Lean& lean) {
  Pose T = topDownPose(p_W, yaw_rad);
  T.linear() = T.linear() * Eigen::AngleAxisd(lean.tilt_rad, Vec3::UnitY()).toRotationMatrix() *
               Eigen::AngleAxisd(lean.pitch_rad, Vec3::UnitX()).toRotationMatrix();
  return T;
}

Pose backAlongTool(const Pose& T, double d_m) {
  Pose out = T;
  out.translation() -= d_m * T.linear().col(2);
  return out;
}

double yawOf(const Pose& T) { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); }

}  // namespace rfgrasp::geometry
