#pragma once
// Checks that every Arm implementation applies before moving, so that real and simulated arms
// refuse the same commands with the same messages.

#include "core/common/error.hpp"
#include "core/geometry/joints.hpp"
#include "core/hw/types.hpp"

namespace rfgrasp::hw {

/// Validates a trajectory against limits: at least two points, strictly increasing times
/// starting at 0, positions within [lower, upper], and finite-difference velocities within the
/// velocity limits (with `tolerance` relative slack for rounding). The error names the
/// waypoint and joint.
Expected<void> checkTrajectory(const JointTrajectory& trajectory, const JointLimits& limits,
                               double tolerance = 1e-6);

/// Linear interpolation of the trajectory at time t (clamped to its ends).
JointVector sampleTrajectory(const JointTrajectory& trajectory, double t_s);

/// Total duration of a trajectory.
double trajectoryDuration(const JointTrajectory& trajectory);

/// How long a joint-linear segment from `from` to `to` takes with no joint above
/// `velocity_fraction` of its velocity limit, and at least `min_s`.
double segmentDuration(const JointVector& from, const JointVector& to, const JointLimits& limits,
                       double velocity_fraction, double min_s);

/// A trajectory from `from` to `to` that moves every joint with a trapezoidal profile, time-
/// scaled so that no joint exceeds `velocity_fraction` of its velocity limit or its
/// acceleration limit. `steps` waypoints after the start.
JointTrajectory timeParameterize(const JointVector& from, const JointVector& to,
                                 const JointLimits& limits, double velocity_fraction = 0.5,
                                 int steps = 20);

}  // namespace rfgrasp::hw
