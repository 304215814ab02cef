#pragma once
// Where to put the wrist camera for a hand-eye calibration: views of the board from a fixed
// distance, tilted about two axes and turned about the optical axis, so that the motions between
// them determine T_F_C (see solveHandEye).

#include <vector>

#include "core/calibration/charuco_board.hpp"
#include "core/common/error.hpp"
#include "core/geometry/joints.hpp"
#include "core/geometry/pose.hpp"
#include "core/robot/robot_model.hpp"

namespace rfgrasp::calibration {

struct ViewPoseOptions {
  int count = 12;            ///< views to propose (at least 3)
  double distance_m = 0.45;  ///< camera to board centre; the 5 x 7 board fills ~80% of a D415
  double max_tilt_rad = geometry::degToRad(25.0);  ///< line of sight off the board's normal
  double max_roll_rad = geometry::degToRad(30.0);  ///< turn about the optical axis
};

/// `options.count` camera poses T_W_C, each looking at the centre of the board placed at T_W_T
/// from options.distance_m: the first straight on, the others with their line of sight tilted
/// towards directions spread around the normal (alternately by max_tilt and 0.6 max_tilt) and
/// turned about it by 0, +max_roll or -max_roll in turn. The camera's image x runs along the
/// board's x when the roll is 0.
std::vector<geometry::Pose> handEyeCameraPoses(const CharucoBoardSpec& spec,
                                               const geometry::Pose& T_W_T,
                                               const ViewPoseOptions& options = {});

/// A view the arm can take.
struct HandEyeView {
  geometry::Pose T_W_C = geometry::Pose::Identity();  ///< the camera pose asked for
  JointVector q = JointVector::Zero();                ///< joints that give it (model's T_F_C)
};

struct HandEyeViewPlan {
  std::vector<HandEyeView> views;  ///< in handEyeCameraPoses' order, unreachable ones left out
  int unreachable = 0;             ///< proposed views no IK solution within limits reaches
};

/// handEyeCameraPoses turned into joint states through `model`'s inverse kinematics, with its
/// current flange-to-camera transform (the URDF's nominal mount before a calibration). Each view
/// takes the solution nearest the previous view's (RobotModel::inverseKinematicsNearest; the
/// first nearest `seed`, e.g. the home pose), so the arm stays on one IK branch. kUnreachable when
/// fewer than 3 views are reachable: move the board closer to the arm or reduce the tilt. Collision
/// checking is the caller's.
Expected<HandEyeViewPlan> handEyeViews(const robot::RobotModel& model, const CharucoBoardSpec& spec,
                                       const geometry::Pose& T_W_T, const JointVector& seed,
                                       const ViewPoseOptions& options = {});

}  // namespace rfgrasp::calibration
