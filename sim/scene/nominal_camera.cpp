#include "sim/scene/nominal_camera.hpp"

#include <array>
#include <cmath>

namespace rfgrasp::sim {
namespace {

geometry::Pose dh(double theta, double d, double a, double alpha) {
  // Standard DH: Rz(theta) Tz(d) Tx(a) Rx(alpha).
  geometry::Pose T = geometry::Pose::Identity();
  T.rotate(Eigen::AngleAxisd(theta, geometry::Vec3::UnitZ()));
  T.translate(geometry::Vec3(a, 0.0, d));
  T.rotate(Eigen::AngleAxisd(alpha, geometry::Vec3::UnitX()));
  return T;
}

}  // namespace

geometry::Pose nominalCameraPose(const JointVector& q) {
  using geometry::kPi;
  constexpr std::array<double, 6> d = {0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996};
  constexpr std::array<double, 6> a = {0.0, -0.425, -0.3922, 0.0, 0.0, 0.0};
  constexpr std::array<double, 6> alpha = {kPi / 2, 0.0, 0.0, kPi / 2, -kPi / 2, 0.0};
  geometry::Pose T = geometry::Pose::Identity();
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    T = T * dh(q[i], d[k], a[k], alpha[k]);
  }
  const geometry::Pose T_F_L = geometry::poseFromXyzRpy(geometry::Vec3(0.0, -0.08, 0.03),
                                                        geometry::Vec3(0.0, -kPi / 2, 0.0));
  const geometry::Pose T_L_C =
      geometry::poseFromXyzRpy(geometry::Vec3::Zero(), geometry::Vec3(-kPi / 2, 0.0, -kPi / 2));
  return T * T_F_L * T_L_C;
}

JointVector defaultInitialQ() {
  JointVector q;
  q << 3.04, -1.95, 1.65, -1.72, -1.5708, 1.5708;
  return q;
}

}  // namespace rfgrasp::sim
