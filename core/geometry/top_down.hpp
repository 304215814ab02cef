#pragma once
// The tool pointing straight down, as every grasp, view and carry of the cell is made: the
// tool's z along world -z, turned by a yaw about world z.

#include "core/geometry/pose.hpp"

namespace rfgrasp::geometry {

/// The pose at p_W whose z axis points down and whose x axis lies at yaw_rad about world z.
Pose topDownPose(const Vec3& p_W, double yaw_rad);

/// topDownPose(p_W, yaw_rad) leaning by tilt_rad about its own y axis at p_W: the tool's top
/// (its -z side) tips toward the pose's -x for a positive tilt. yawOf gives yaw_rad back.
Pose graspPose(const Vec3& p_W, double yaw_rad, double tilt_rad);

/// T moved d_m back along its own z axis (a tool's approach direction): up the tool, toward the
/// flange, for d_m > 0. For a top-down pose, d_m straight up.
Pose backAlongTool(const Pose& T, double d_m);

/// The yaw about world z of a pose's x axis: topDownPose's yaw for a top-down pose.
double yawOf(const Pose& T);

}  // namespace rfgrasp::geometry
