#include "core/geometry/top_down.hpp"

#include <cmath>

namespace rfgrasp::geometry {

Pose topDownPose(const Vec3& p_W, double yaw_rad) {
  Pose T = Pose::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()) * Eigen::AngleAxisd(kPi, Vec3::UnitX()))
                   .toRotationMatrix();
  T.translation() = p_W;
  return T;
}

Pose graspPose(const Vec3& p_W, double yaw_rad, double tilt_rad) {
  Pose T = topDownPose(p_W, yaw_rad);
  T.linear() = T.linear() * Eigen::AngleAxisd(tilt_rad, Vec3::UnitY()).toRotationMatrix();
  return T;
}

Pose backAlongTool(const Pose& T, double d_m) {
  Pose out = T;
  out.translation() -= d_m * T.linear().col(2);
  return out;
}

double yawOf(const Pose& T) { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); }

}  // namespace rfgrasp::geometry
