#include "sim/drivers/calibration_errors.hpp"

#include <fmt/format.h>

#include <cmath>
#include <random>

namespace rfgrasp::sim {

namespace {

// A rigid error whose translation and rotation vector are isotropic Gaussians with the given
// RMS magnitudes.
geometry::Pose drawRigid(std::mt19937_64& rng, double rms_m, double rms_rad) {
  std::normal_distribution<double> t(0.0, rms_m / std::sqrt(3.0));
  std::normal_distribution<double> r(0.0, rms_rad / std::sqrt(3.0));
  geometry::Pose T = geometry::Pose::Identity();
  const geometry::Vec3 p(t(rng), t(rng), t(rng));
  const geometry::Vec3 w(r(rng), r(rng), r(rng));
  const double angle = w.norm();
  if (angle > 0.0) T.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  T.translation() = p;
  return T;
}

std::string rigid(const geometry::Pose& T) {
  const geometry::Vec3 p = 1e3 * T.translation();
  return fmt::format("({:.2f}, {:.2f}, {:.2f}) mm, {:.3f} deg", p.x(), p.y(), p.z(),
                     geometry::radToDeg(rotationError_rad(T)));
}

}  // namespace

double translationError_m(const geometry::Pose& T) { return T.translation().norm(); }

double rotationError_rad(const geometry::Pose& T) {
  return Eigen::AngleAxisd(T.rotation()).angle();
}

CalibrationErrors drawCalibrationErrors(std::uint64_t seed, const std::vector<int>& antenna_ports,
                                        const CalibrationErrorSigmas& sigmas) {
  // Its own stream, apart from the cell's other draws from the same seed.
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 0xCA1B);
  CalibrationErrors e;
  e.T_Cc_Ct = drawRigid(rng, sigmas.hand_eye_m, sigmas.hand_eye_rad);
  std::normal_distribution<double> joint(0.0, sigmas.encoder_rad);
  for (int j = 0; j < kArmDof; ++j) e.encoder_offset_rad[j] = joint(rng);
  for (int port : antenna_ports) {
    e.antennas.push_back({port, drawRigid(rng, sigmas.antenna_m, sigmas.antenna_rad)});
  }
  return e;
}

std::string describe(const CalibrationErrors& e) {
  const JointVector mrad = 1e3 * e.encoder_offset_rad;
  std::string s = fmt::format(
      "hand-eye {}; encoder offsets ({:.2f}, {:.2f}, {:.2f}, {:.2f}, {:.2f}, {:.2f}) mrad",
      rigid(e.T_Cc_Ct), mrad[0], mrad[1], mrad[2], mrad[3], mrad[4], mrad[5]);
  for (const auto& a : e.antennas) s += fmt::format("; antenna {} {}", a.port, rigid(a.T_Ac_At));
  return s;
}

}  // namespace rfgrasp::sim
