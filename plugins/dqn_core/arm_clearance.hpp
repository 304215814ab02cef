#pragma once
// Whether the arm itself, not only the gripper, clears what the heightmap shows on the way to a
// top-down grasp. gripper_clearance.hpp checks the fingers, the gripper body and the camera
// against the crop; the wrist and forearm links hang off to one side above them and, at the
// bottom of a tall bin or beside a box, meet its walls. The engine reaches a grasp down a
// column along the tool's axis, vertical unless the grasp leans (over the top at the carry
// height, to the approach point, down to the grasp; core/engine/mechanical_search.cpp), with
// IK solutions that continue the arm's home branch. This check places the links' URDF collision
// shapes at the IK solution of a few tcp points along that column and compares each with the
// heightmap cells beneath it: a cylinder exactly (its lowest point over each cell), any other
// shape by the robot model's spheres, which cover it.

#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/robot/robot_model.hpp"
#include "core/vision/heightmap.hpp"
#include "plugins/sdk/grasp_policy.hpp"

namespace rfgrasp::dqn {

struct ArmCheckOptions {
  /// Every link is grown by this, for the heightmap's sake: the top of a thin wall seen from
  /// above comes out low or in gaps (its edge pixels mix with the floor beyond), and heights
  /// are fused over frames; the 2 mm cells themselves are accounted for exactly, each by its
  /// whole footprint. The links need none: their URDF collision shapes, which the check uses as
  /// they are, are larger than the arm (the forearm's cylinder has a 5 cm radius, its tube
  /// 4.3 cm). At 3 mm, a forearm that the check passed met a bin's 8 mm wall 4 mm deep (Table I
  /// seed 9408).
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
  std::vector<std::string> skip_links = {"base_link",   "shoulder_link", "gripper_base",
                                         "finger_left", "finger_right",  "camera_link"};
};

/// Heightmap-side view of one sphere: true when a cell under the sphere (within its grown
/// radius horizontally) rises into it. Cells outside the heightmap are not known and count as
/// clear (the table).
bool sphereHitsHeightmap(const vision::Heightmaps& maps, const geometry::Vec3& center_W,
                         double radius_m);

/// Heightmap-side view of one cylinder (axis from `a_W` along unit `u` for `length_m`, radius
/// `radius_m`, flat ends): true when a cell rises into it, that is, reaches the cylinder's
/// lowest point over some point of the cell. Cells outside the heightmap count as clear.
bool cylinderHitsHeightmap(const vision::Heightmaps& maps, const geometry::Vec3& a_W,
                           const geometry::Vec3& u, double length_m, double radius_m);

/// The check for one request: the heightmaps' highest point, and that of each block of 8 x 8
/// cells, are found once, so links well above everything cost nothing and a link over a wall
/// looks only at the cells of the wall's blocks.
class ArmClearance {
 public:
  ArmClearance(const robot::RobotModel& robot, const vision::Heightmaps& maps,
               ArmCheckOptions options = {});
  /// Checks the grasp's column. kUnreachable when no IK solution reaches a pose of the column,
  /// or when a sphere meets the heightmap; the message names the link and the tcp height.
  [[nodiscard]] Expected<void> check(const plugin::GraspDecision& grasp) const;

 private:
  struct Cylinder {
    std::string link;
    geometry::Pose T_L_S;  ///< the shape in its link's frame, axis along z, centred
    double radius_m = 0.0, length_m = 0.0;
  };
  const robot::RobotModel& robot_;
  const vision::Heightmaps& maps_;
  ArmCheckOptions options_;
  double top_m_ = 0.0;              ///< highest cell above the table
  std::vector<float> block_top_m_;  ///< highest cell of each block (kBlock x kBlock cells)
  int block_cols_ = 0;
  std::vector<Cylinder> cylinders_;        ///< the checked links' cylinders
  std::vector<std::string> sphere_links_;  ///< checked links with other shapes: their spheres
};

}  // namespace rfgrasp::dqn
