#pragma once
// Whether the arm itself, not only the gripper, clears what the heightmap shows on the way to a
// top-down grasp. gripper_clearance.hpp checks the fingers, the gripper body and the camera
// against the crop; the wrist and forearm links hang off to one side above them and, at the
// bottom of a tall bin or beside a box, meet its walls. The engine reaches a grasp down a
// column along the tool's axis, vertical unless the grasp leans (over the top at the carry
// height, to the approach point, down to the grasp; core/engine/mechanical_search.cpp), with
// IK solutions that continue the arm's home branch. This check places the robot model's
// collision spheres at the IK solution of a few tcp points along that column and compares each
// sphere with the heightmap cells beneath it.

#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/robot/robot_model.hpp"
#include "core/vision/heightmap.hpp"
#include "plugins/sdk/grasp_policy.hpp"

namespace rfgrasp::dqn {

struct ArmCheckOptions {
  /// Every sphere is grown by this, for the heightmap's sake: its 2 mm cells, depth noise and
  /// heights fused over frames. The links need none: their spheres cover the URDF's collision
  /// shapes (RobotModel's cover, bulging up to 6 mm past a cylinder between two spheres), and
  /// those shapes are larger than the arm (the forearm's cylinder has a 5 cm radius, its tube
  /// 4.3 cm).
  double margin_m = 0.006;
  /// The column checked: from the grasp up to this far along the tool's axis, in steps of
  /// step_m.
  double column_height_m = 0.15;
  double step_m = 0.05;
  /// The IK branch: solutions are taken nearest this configuration (the cell's home), the way
  /// the engine's moves continue from home.
  JointVector seed_q = (JointVector() << M_PI, -1.2, 1.0, -1.37, -1.57, 0.0).finished();
  /// Links not checked here: the base stays put, and the gripper, fingers and camera are
  /// checked by their footprints (gripper_clearance.hpp), which are exact where spheres are not.
  std::vector<std::string> skip_links = {"base_link", "shoulder_link", "gripper_base",
                                         "finger_left", "finger_right", "camera_link"};
};

/// Heightmap-side view of one sphere: true when a cell under the sphere (within its grown
/// radius horizontally) rises into it. Cells outside the heightmap are not known and count as
/// clear (the table).
bool sphereHitsHeightmap(const vision::Heightmaps& maps, const geometry::Vec3& center_W,
                         double radius_m);

/// The check for one request: the heightmaps' highest point is found once, so spheres well
/// above everything cost nothing.
class ArmClearance {
 public:
  ArmClearance(const robot::RobotModel& robot, const vision::Heightmaps& maps,
               ArmCheckOptions options = {});
  /// Checks the grasp's column. kUnreachable when no IK solution reaches a pose of the column,
  /// or when a sphere meets the heightmap; the message names the link and the tcp height.
  [[nodiscard]] Expected<void> check(const plugin::GraspDecision& grasp) const;

 private:
  const robot::RobotModel& robot_;
  const vision::Heightmaps& maps_;
  ArmCheckOptions options_;
  double top_m_ = 0.0;  ///< highest cell above the table
};

}  // namespace rfgrasp::dqn
