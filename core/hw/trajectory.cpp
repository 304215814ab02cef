#include "core/hw/trajectory.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace rfgrasp::hw {

const char* toString(FaultKind kind) {
  switch (kind) {
    case FaultKind::kNone:
      return "none";
    case FaultKind::kProtectiveStop:
      return "protective_stop";
    case FaultKind::kEmergencyStop:
      return "emergency_stop";
    case FaultKind::kLimitViolation:
      return "limit_violation";
    case FaultKind::kCommunication:
      return "communication";
    case FaultKind::kDevice:
      return "device";
  }
  return "unknown";
}

Expected<void> checkTrajectory(const JointTrajectory& trajectory, const JointLimits& limits,
                               double tolerance) {
  const auto& pts = trajectory.points;
  if (pts.size() < 2) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("trajectory has {} point(s); it needs a start and at least one more",
                            pts.size()));
  }
  if (std::abs(pts.front().time_from_start_s) > 1e-12) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("trajectory must start at time 0, first point is at {} s",
                            pts.front().time_from_start_s));
  }
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const JointVector& q = pts[i].q;
    if (!q.allFinite()) {
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("waypoint {} has a non-finite joint position", i));
    }
    for (int j = 0; j < kArmDof; ++j) {
      if (q[j] < limits.lower_rad[j] - tolerance || q[j] > limits.upper_rad[j] + tolerance) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("waypoint {} joint {} at {:.4f} rad is outside its limits "
                                "[{:.4f}, {:.4f}] rad",
                                i, j + 1, q[j], limits.lower_rad[j], limits.upper_rad[j]));
      }
    }
    if (i == 0) continue;
    const double dt = pts[i].time_from_start_s - pts[i - 1].time_from_start_s;
    if (!(dt > 0.0)) {
      return fail(
          ErrorCode::kInvalidArgument,
          fmt::format("waypoint {} is not later than waypoint {} (times must increase)", i, i - 1));
    }
    for (int j = 0; j < kArmDof; ++j) {
      const double v = std::abs(q[j] - pts[i - 1].q[j]) / dt;
      if (v > limits.velocity_rad_s[j] * (1.0 + tolerance)) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("segment {}->{} moves joint {} at {:.4f} rad/s, above its limit "
                                "of {:.4f} rad/s; slow the trajectory down",
                                i - 1, i, j + 1, v, limits.velocity_rad_s[j]));
      }
    }
  }
  return {};
}

double trajectoryDuration(const JointTrajectory& trajectory) {
  return trajectory.points.empty() ? 0.0 : trajectory.points.back().time_from_start_s;
}

JointVector sampleTrajectory(const JointTrajectory& trajectory, double t_s) {
  const auto& pts = trajectory.points;
  RFGRASP_CHECK(!pts.empty(), "sampling an empty trajectory");
  if (t_s <= pts.front().time_from_start_s) return pts.front().q;
  if (t_s >= pts.back().time_from_start_s) return pts.back().q;
  auto it = std::upper_bound(pts.begin(), pts.end(), t_s, [](double t, const TrajectoryPoint& p) {
    return t < p.time_from_start_s;
  });
  const TrajectoryPoint& b = *it;
  const TrajectoryPoint& a = *(it - 1);
  const double s = (t_s - a.time_from_start_s) / (b.time_from_start_s - a.time_from_start_s);
  return a.q + s * (b.q - a.q);
}

double segmentDuration(const JointVector& from, const JointVector& to, const JointLimits& limits,
                       double velocity_fraction, double min_s) {
  return std::max(
      min_s, ((to - from).cwiseAbs().array() / (velocity_fraction * limits.velocity_rad_s.array()))
                 .maxCoeff());
}

JointTrajectory timeParameterize(const JointVector& from, const JointVector& to,
                                 const JointLimits& limits, double velocity_fraction, int steps) {
  RFGRASP_CHECK(velocity_fraction > 0.0 && velocity_fraction <= 1.0,
                "velocity_fraction must be in (0, 1]");
  RFGRASP_CHECK(steps >= 1, "steps must be at least 1");
  // A trapezoidal profile s(t) in [0, 1] that accelerates for T/4, cruises and decelerates for
  // T/4 peaks at ds/dt = 4/(3T) and |d2s/dt2| = 16/(3T^2). Choose the smallest T for which the
  // slowest joint (move length d) stays within v = fraction*limit and a = fraction*limit.
  double duration = 0.0;
  for (int j = 0; j < kArmDof; ++j) {
    const double d = std::abs(to[j] - from[j]);
    const double v = velocity_fraction * limits.velocity_rad_s[j];
    const double a = velocity_fraction * limits.acceleration_rad_s2[j];
    duration = std::max({duration, 4.0 * d / (3.0 * v), std::sqrt(16.0 * d / (3.0 * a))});
  }
  duration = std::max(duration, 1e-3);
  const double ta = duration / 4.0;
  const double vmax = 1.0 / (duration - ta);
  auto profile = [&](double t) {
    if (t < ta) return 0.5 * vmax / ta * t * t;
    if (t < duration - ta) return vmax * (t - 0.5 * ta);
    const double r = duration - t;
    return 1.0 - 0.5 * vmax / ta * r * r;
  };
  JointTrajectory out;
  out.points.reserve(static_cast<std::size_t>(steps) + 1);
  for (int k = 0; k <= steps; ++k) {
    const double t = duration * k / steps;
    out.points.push_back({from + profile(t) * (to - from), t});
  }
  return out;
}

}  // namespace rfgrasp::hw
