#pragma once
// The wrist camera's pose for a joint state without loading the URDF: the UR5e's published DH
// chain and the camera mount of configs/robots/ur5e_cell.urdf (tool0 -> camera_link at
// xyz (0, -0.08, 0.03), rpy (0, -pi/2, 0); optical frame rpy (-pi/2, 0, -pi/2)).
//
// The generator uses it when the caller passes no camera model; callers that have a
// robot::RobotModel pass its cameraPose instead (a test checks that the two agree).

#include "core/geometry/joints.hpp"
#include "core/geometry/pose.hpp"

namespace rfgrasp::sim {

/// T_W_C of the optical frame (z forward, x right, y down) with the arm's base at the origin.
geometry::Pose nominalCameraPose(const JointVector& q);

/// The default initial joint state: the camera about 0.6 m above the table, tilted ~26 deg
/// forward, looking at about (0.65, 0.0, 0.0) with image-up pointing away from the arm.
JointVector defaultInitialQ();

}  // namespace rfgrasp::sim
