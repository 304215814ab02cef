#include "core/robot/ur_kinematics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace rfgrasp::robot {

using geometry::kPi;
using geometry::Pose;
using geometry::Vec3;

namespace {

constexpr std::array<double, kArmDof> kAlpha = {kPi / 2, 0.0, 0.0, kPi / 2, -kPi / 2, 0.0};

std::array<double, kArmDof> aOf(const UrDh& dh) { return {0.0, dh.a2, dh.a3, 0.0, 0.0, 0.0}; }
std::array<double, kArmDof> dOf(const UrDh& dh) { return {dh.d1, 0.0, 0.0, dh.d4, dh.d5, dh.d6}; }

// One DH link transform Rz(theta) Tz(d) Tx(a) Rx(alpha), written out.
Pose dhLink(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  Pose T = Pose::Identity();
  T.linear() << ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca;
  T.translation() << a * ct, a * st, d;
  return T;
}

// Pose error as a 6-vector (position, then rotation as angle-axis), of `actual` w.r.t. target.
Eigen::Matrix<double, 6, 1> poseResidual(const Pose& target, const Pose& actual) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = target.translation() - actual.translation();
  const Eigen::AngleAxisd aa(target.linear() * actual.linear().transpose());
  e.tail<3>() = aa.angle() * aa.axis();
  return e;
}

Eigen::Matrix<double, 6, kArmDof> dhJacobian(const UrDh& dh, const JointVector& q) {
  const auto a = aOf(dh);
  const auto d = dOf(dh);
  std::array<Pose, kArmDof + 1> f;
  f[0] = Pose::Identity();
  for (int k = 0; k < kArmDof; ++k) f[k + 1] = f[k] * dhLink(q[k], d[k], a[k], kAlpha[k]);
  Eigen::Matrix<double, 6, kArmDof> J;
  const Vec3 p = f[kArmDof].translation();
  for (int k = 0; k < kArmDof; ++k) {
    const Vec3 z = f[k].linear().col(2);
    J.block<3, 1>(0, k) = z.cross(p - f[k].translation());
    J.block<3, 1>(3, k) = z;
  }
  return J;
}

// Newton steps on the closed-form answer remove the rounding that acos/atan2 chains leave
// near singular configurations; kept only if they reduce the residual.
JointVector polish(const UrDh& dh, const Pose& target, JointVector q) {
  double err = poseResidual(target, urForward(dh, q)).norm();
  for (int it = 0; it < 4 && err > 1e-14; ++it) {
    const auto J = dhJacobian(dh, q);
    const auto e = poseResidual(target, urForward(dh, q));
    const JointVector step = J.completeOrthogonalDecomposition().solve(e);
    const JointVector q2 = q + step;
    const double err2 = poseResidual(target, urForward(dh, q2)).norm();
    if (!(err2 < err)) break;
    q = q2;
    err = err2;
  }
  return q;
}

double clampUnit(double x) { return std::clamp(x, -1.0, 1.0); }

}  // namespace

Pose urForward(const UrDh& dh, const JointVector& q) {
  const auto a = aOf(dh);
  const auto d = dOf(dh);
  Pose T = Pose::Identity();
  for (int k = 0; k < kArmDof; ++k) T = T * dhLink(q[k], d[k], a[k], kAlpha[k]);
  return T;
}

std::optional<UrDh> detectUrDh(const std::array<Pose, kArmDof>& origin,
                               const std::array<Vec3, kArmDof>& axis, const Pose& /*T_6_F*/) {
  // Read the parameters off the origins as the UR structure places them, then accept them only
  // if the chain reproduces the DH product at many configurations.
  UrDh dh;
  dh.d1 = origin[0].translation().z();
  dh.a2 = origin[2].translation().x();
  dh.a3 = origin[3].translation().x();
  dh.d4 = origin[3].translation().z();
  dh.d5 = -origin[4].translation().y();
  dh.d6 = origin[5].translation().y();
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  auto next = [&state] {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return (static_cast<double>(state >> 11) / 9007199254740992.0) * 2.0 * kPi - kPi;
  };
  for (int trial = 0; trial < 32; ++trial) {
    JointVector q;
    for (int j = 0; j < kArmDof; ++j) q[j] = next();
    Pose T = Pose::Identity();
    for (int k = 0; k < kArmDof; ++k) T = T * origin[k] * Eigen::AngleAxisd(q[k], axis[k]);
    const Pose D = urForward(dh, q);
    if ((T.matrix() - D.matrix()).cwiseAbs().maxCoeff() > 1e-9) return std::nullopt;
  }
  return dh;
}

Expected<std::vector<JointVector>> solveUrIk(const UrDh& dh, const Pose& T_0_6,
                                             double theta6_hint) {
  const Eigen::Matrix3d& R = T_0_6.linear();
  const Vec3 p06 = T_0_6.translation();
  // Wrist centre (origin of frame 5): back off d6 along the tool z.
  const Vec3 p05 = p06 - dh.d6 * R.col(2);
  const double r05 = std::hypot(p05.x(), p05.y());
  if (r05 < std::abs(dh.d4) - 1e-12) {
    return fail(ErrorCode::kUnreachable,
                fmt::format("unreachable: the wrist centre is {:.4f} m from the base axis, less "
                            "than the shoulder offset {:.4f} m",
                            r05, std::abs(dh.d4)));
  }
  const double psi = std::atan2(p05.y(), p05.x());
  const double phi = std::acos(clampUnit(dh.d4 / r05));

  std::vector<JointVector> out;
  double closest_reach_excess = 1e9;
  for (int s1 : {1, -1}) {
    const double t1 = psi + s1 * phi + kPi / 2;
    const double c1 = std::cos(t1), s1v = std::sin(t1);
    const double c5arg = (p06.x() * s1v - p06.y() * c1 - dh.d4) / dh.d6;
    if (std::abs(c5arg) > 1.0 + 1e-9) continue;
    const double t5abs = std::acos(clampUnit(c5arg));
    for (int s5 : {1, -1}) {
      const double t5 = s5 * t5abs;
      const double st5 = std::sin(t5);
      // Joint 6 from the base's x and y axes seen in the tool frame (rows of R).
      double t6 = theta6_hint;
      if (std::abs(st5) > 1e-10) {
        t6 =
            std::atan2((-R(0, 1) * s1v + R(1, 1) * c1) / st5, (R(0, 0) * s1v - R(1, 0) * c1) / st5);
      }
      // Frame 4 in frame 1: strip joints 1, 5 and 6.
      const Pose T01 = dhLink(t1, dh.d1, 0.0, kAlpha[0]);
      const Pose T46 = dhLink(t5, dh.d5, 0.0, kAlpha[4]) * dhLink(t6, dh.d6, 0.0, kAlpha[5]);
      const Pose T14 = T01.inverse() * T_0_6 * T46.inverse();
      const double x = T14.translation().x();
      const double y = T14.translation().y();
      const double c3 = (x * x + y * y - dh.a2 * dh.a2 - dh.a3 * dh.a3) / (2.0 * dh.a2 * dh.a3);
      if (std::abs(c3) > 1.0 + 1e-9) {
        closest_reach_excess = std::min(closest_reach_excess, std::abs(c3) - 1.0);
        continue;
      }
      const double t3abs = std::acos(clampUnit(c3));
      for (int s3 : {1, -1}) {
        const double t3 = s3 * t3abs;
        const double t2 =
            std::atan2(y, x) - std::atan2(dh.a3 * std::sin(t3), dh.a2 + dh.a3 * std::cos(t3));
        const Pose T13 = dhLink(t2, 0.0, dh.a2, 0.0) * dhLink(t3, 0.0, dh.a3, 0.0);
        const Pose T34 = T13.inverse() * T14;
        const double t4 = std::atan2(T34.linear()(1, 0), T34.linear()(0, 0));
        JointVector q;
        q << t1, t2, t3, t4, t5, t6;
        q = polish(dh, T_0_6, q);
        for (int j = 0; j < kArmDof; ++j) q[j] = geometry::wrapAngle(q[j]);
        const bool duplicate = std::any_of(out.begin(), out.end(), [&](const JointVector& o) {
          for (int j = 0; j < kArmDof; ++j) {
            if (std::abs(geometry::wrapAngle(o[j] - q[j])) > 1e-9) return false;
          }
          return true;
        });
        if (!duplicate) out.push_back(q);
        if (t3abs == 0.0) break;  // elbow straight: both signs are the same solution
      }
      if (t5abs == 0.0) break;
    }
  }
  if (out.empty()) {
    return fail(ErrorCode::kUnreachable,
                closest_reach_excess < 1e9
                    ? "unreachable: the target is beyond the arm's reach (or inside its "
                      "minimum reach)"
                    : "unreachable: no wrist configuration reaches this orientation at this "
                      "position");
  }
  return out;
}

std::optional<JointVector> representativeWithinLimits(const JointVector& q,
                                                      const JointLimits& limits,
                                                      const JointVector& seed) {
  JointVector out;
  for (int j = 0; j < kArmDof; ++j) {
    std::optional<double> best;
    for (int k = -3; k <= 3; ++k) {
      const double c = q[j] + 2.0 * kPi * k;
      if (c < limits.lower_rad[j] - 1e-12 || c > limits.upper_rad[j] + 1e-12) continue;
      if (!best || std::abs(c - seed[j]) < std::abs(*best - seed[j])) best = c;
    }
    if (!best) return std::nullopt;
    out[j] = std::clamp(*best, limits.lower_rad[j], limits.upper_rad[j]);
  }
  return out;
}

}  // namespace rfgrasp::robot
