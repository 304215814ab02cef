#pragma once
// The grasps the cell's grasp policies make: how deep below a surface the fingertips close, how
// low the tcp may go, and the leans off straight down that a policy may choose. One set, read by
// the policies (dqn_core's PolicyParams defaults) and by the scene generator's check that some
// such grasp of a target exists (sim/world/graspability), so that the two cannot disagree.

#include <vector>

namespace rfgrasp::plugin {

struct GraspSet {
  double depth_m = 0.02;       ///< the tcp this far below the surface it closes on
  double min_tcp_z_m = 0.018;  ///< never lower above the table (the fingers would hit it)
  /// Leans of the tool off straight down, smallest first, each taken either way (radians; at
  /// most kMaxGraspTilt_rad): where nothing clears straight down, a wall beside the target
  /// passes under the leaning gripper body and camera.
  std::vector<double> leans_rad = {0.3, 0.5};
};

}  // namespace rfgrasp::plugin
