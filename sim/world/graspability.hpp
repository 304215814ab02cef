#pragma once
// Whether the arm can pick a target where a scene puts it, on the true geometry: the scene
// generator's rule for the cell's scenes (keepCellLayout) and the benchmark's measure of the
// room a grasp has (fixedGraspClearance). The grasps tried are the cell's (plugin::GraspSet).
// Here, not in sim/scene, because they need the arm's collision shapes against the fixed bodies
// (FixedClearance, Bullet), which sim/world holds and sim/scene must not depend on.

#include <optional>

#include "core/geometry/joints.hpp"
#include "core/geometry/pose.hpp"
#include "core/robot/robot_model.hpp"
#include "sim/scene/generator.hpp"
#include "sim/scene/scene.hpp"

namespace rfgrasp::sim {

/// What a cell keeps of its layout for the generator.
struct CellLayout {
  JointVector home_q = JointVector::Zero();  ///< the arm's home, the seed of every IK here
  /// Where the engine sets aside what it lifts by mistake, kept clear within
  /// kSetAsideClearRadius_m (room for an item; what spans more goes where the camera saw room).
  geometry::Vec3 set_aside_p_W = geometry::Vec3::Zero();
  /// How high above a grasp the checks go up its column: above the engine's approach height,
  /// since the lift after the grasp goes higher still.
  double column_m = 0.17;
};
inline constexpr double kSetAsideClearRadius_m = 0.10;

/// The generator's settings for a cell's scenes: the set-aside place kept clear, and the target
/// where `robot` reaches it straight from above from the column's height (reachableFromAbove)
/// and where some grasp of it keeps the arm clear of what it cannot push away
/// (graspableAmongFixed). `robot` must outlive the use of `options`.
void keepCellLayout(const CellLayout& layout, const robot::RobotModel& robot,
                    GeneratorOptions& options);

/// Whether the tcp reaches p_W pointing down, and approach_m straight above it, at one yaw at
/// least (of 8 over half a turn: the gripper is symmetric).
bool reachableFromAbove(const robot::RobotModel& robot, const JointVector& seed_q,
                        const geometry::Vec3& p_W, double approach_m);

/// Whether some grasp of an item whose top is at top_W keeps every link of the arm (its URDF
/// collision shapes, as the simulated arm has them) clear of the fixed occluders and bins of
/// `scene`, all the way down the grasp's column from approach_m up the tool's line: at the
/// GraspSet's depth below the top at its centre or 1 cm to a side, at 16 yaws over a full turn
/// (the camera sits to one side), straight down or leaning by the GraspSet's leans each way
/// about either axis. A target behind a tall wall or at the bottom of a deep bin, where every
/// such grasp drives the wrist or the forearm into a wall, is one no system could pick.
bool graspableAmongFixed(const robot::RobotModel& robot, const JointVector& seed_q,
                         const geometry::Vec3& top_W, double approach_m, const Scene& scene);

/// How far from the fixed occluders and bins of `scene` the best grasp of the item keeps the
/// arm: over grasps as graspableAmongFixed tries them but at a 5 x 5 grid of points 1 cm apart
/// about the top's centre (the policies grasp anywhere on the top), the largest of each one's
/// least distance between a link and a fixed body down its column, capped at beyond_m; negative
/// where every grasp drives a link into one (the least overlap); empty where the arm reaches
/// none of them. Above 0 wherever graspableAmongFixed holds (its grasps are among these). What
/// a scene leaves here is the room a grasp policy has for its own safety margin against what it
/// saw: a target whose only clear grasps pass millimetres from a wall is at the edge of what
/// any system can pick.
std::optional<double> fixedGraspClearance(const robot::RobotModel& robot, const JointVector& seed_q,
                                          const geometry::Vec3& top_W, double approach_m,
                                          const Scene& scene, double beyond_m = 0.05);

/// fixedGraspClearance of an object of `scene` as keepCellLayout has the generator check a
/// target: at the object's top, from the cell's home, the layout's column up.
std::optional<double> objectFixedClearance(const CellLayout& layout, const robot::RobotModel& robot,
                                           const Scene& scene, const Object& object);

}  // namespace rfgrasp::sim
