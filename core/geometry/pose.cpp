#include "core/geometry/pose.hpp"

#include <algorithm>
#include <cmath>

namespace rfgrasp::geometry {

double wrapAngle(double rad) {
  double r = std::remainder(rad, 2.0 * kPi);  // in [-pi, pi]
  if (r <= -kPi) r += 2.0 * kPi;
  return r;
}

Mat3 rotationFromRpy(const Vec3& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

Vec3 rpyFromRotation(const Mat3& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  if (std::abs(std::cos(pitch)) < 1e-12) {
    // Gimbal lock: roll and yaw share one axis; put it all in yaw.
    const double yaw = std::atan2(-R(0, 1), R(1, 1));
    return {0.0, pitch, yaw};
  }
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

Pose poseFromXyzRpy(const Vec3& xyz, const Vec3& rpy) {
  Pose T = Pose::Identity();
  T.linear() = rotationFromRpy(rpy);
  T.translation() = xyz;
  return T;
}

double rotationDistance(const Mat3& A, const Mat3& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle();
}

Pose interpolatePose(const Pose& a, const Pose& b, double s) {
  Pose T = Pose::Identity();
  T.translation() = (1 - s) * a.translation() + s * b.translation();
  T.linear() =
      Eigen::Quaterniond(a.linear()).slerp(s, Eigen::Quaterniond(b.linear())).toRotationMatrix();
  return T;
}

PoseError poseError(const Pose& A, const Pose& B) {
  return {(A.translation() - B.translation()).norm(), rotationDistance(A.linear(), B.linear())};
}

}  // namespace rfgrasp::geometry
