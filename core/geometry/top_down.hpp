#pragma once
// The tool pointing straight down, as every grasp, view and carry of the cell is made: the
// tool's z along world -z, turned by a yaw about world z.

#include "core/geometry/pose.hpp"

namespace rfgrasp::geometry {

/// The pose at p_W whose z axis points down and whose x axis lies at yaw_rad about world z.
Pose topDownPose(const Vec3& p_W, double yaw_rad);

/// How far a tool leans from straight down, about its own axes at the tcp: first about its y
/// axis (a two-finger gripper's closing direction) by tilt_rad, which tips the tool's top (its
/// -z side) toward its -x for a positive tilt; then about its x axis by pitch_rad, which tips
/// the top toward its +y for a positive pitch.
struct Lean {
  double tilt_rad = 0.0;
  double pitch_rad = 0.0;
};

/// The angle between the leaning tool's axis and the vertical.
double leanAngle(const Lean& lean);

/// topDownPose(p_W, yaw_rad) leaning by `lean` (R Ry(tilt) Rx(pitch)), turned about the tcp.
/// yawOf gives yaw_rad back (the pitch turns about the x axis, the tilt keeps it over it).
Pose graspPose(const Vec3& p_W, double yaw_rad, const Lean& lean = {});

/// T moved d_m back along its own z axis (a tool's approach direction): up the tool, toward the
/// flange, for d_m > 0. For a top-down pose, d_m straight up.
Pose backAlongTool(const Pose& T, double d_m);

/// The yaw about world z of a pose's x axis: topDownPose's yaw for a top-down pose.
double yawOf(const Pose& T);

}  // namespace rfgrasp::geometry
