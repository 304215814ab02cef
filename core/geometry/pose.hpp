#pragma once
// Poses, frames and units. Naming: T_A_B is the pose of frame B expressed in frame A, so that
// p_A = T_A_B * p_B; p_W is a point in the world frame; angles are radians, lengths metres.

#include <Eigen/Geometry>
#include <array>
#include <numbers>

namespace rfgrasp::geometry {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Pose = Eigen::Isometry3d;

constexpr double kPi = std::numbers::pi;

constexpr double degToRad(double deg) { return deg * kPi / 180.0; }
constexpr double radToDeg(double rad) { return rad * 180.0 / kPi; }

/// Wraps an angle to (-pi, pi].
double wrapAngle(double rad);

/// Rotation from URDF-style roll-pitch-yaw (fixed axes X, then Y, then Z: R = Rz(y) Ry(p) Rx(r)).
Mat3 rotationFromRpy(const Vec3& rpy);
/// The inverse of rotationFromRpy; pitch is returned in [-pi/2, pi/2].
Vec3 rpyFromRotation(const Mat3& R);

/// A pose from a translation and URDF roll-pitch-yaw.
Pose poseFromXyzRpy(const Vec3& xyz, const Vec3& rpy);

/// Angle of the relative rotation between two orientations, in [0, pi].
double rotationDistance(const Mat3& A, const Mat3& B);

/// The pose a fraction `s` of the way from `a` to `b`: the translation linear, the rotation
/// along the shorter great arc (quaternion slerp). s = 0 gives a, s = 1 gives b.
Pose interpolatePose(const Pose& a, const Pose& b, double s);

/// Translation distance and rotation angle between two poses.
struct PoseError {
  double translation_m = 0.0;
  double rotation_rad = 0.0;
};
PoseError poseError(const Pose& A, const Pose& B);

/// Axis-aligned box [min, max] in some frame (used for workspace bounds).
struct Aabb {
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();
  [[nodiscard]] bool contains(const Vec3& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
  [[nodiscard]] bool valid() const { return (min.array() < max.array()).all(); }
};

}  // namespace rfgrasp::geometry
