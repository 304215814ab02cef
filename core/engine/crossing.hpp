#pragma once
// A way over the top for the tcp, pointing down: the engine carries the gripper, and what it
// holds, across the cell along it, so that they clear the occluders and bins it has seen (a
// joint-space move could sweep them through a wall).

#include <vector>

#include "core/mapping/elevation_memory.hpp"
#include "core/robot/robot_model.hpp"

namespace rfgrasp::engine {

struct CrossingSpec {
  double table_height_m = 0.0;
  double carry_height_m = 0.45;     ///< the tcp's height over the way where the arm reaches it
  double radius_m = 0.08;           ///< how far the gripper, or what it holds, reaches sideways
  double hang_m = 0.0;              ///< how far what it holds hangs below the fingers (0: empty)
  double clearance_m = 0.04;        ///< kept below the fingers, or what they hold, over the way
  double hang_tilt = 0.15;          ///< what is held may tilt: this part of its hang more, wanted
  double step_m = 0.05;             ///< the crossing's points, this far apart in x and y
  double max_joint_step_rad = 0.6;  ///< more in 2 cm of the way is another IK branch
  double max_turn_step_rad = 0.25;  ///< the tool's turn is checked at least this finely
  /// The way the elbow bends at every point (the cell's home side): near full stretch the IK
  /// solution nearest the arm can be the other side, and following it turns the arm over
  /// (elbow down, its upper arm then meets the table at the next grasp).
  robot::RobotModel::ElbowSide elbow = robot::RobotModel::ElbowSide::kPositive;
  /// Where the arm does not reach a point's height with the tool upright, it leans the tool's
  /// top toward the base, by each of these in turn (the first 0: upright where it reaches).
  std::vector<double> tilts_rad = {0.0, 0.2, 0.35};
};

struct Crossing {
  bool ok = false;
  /// The tcp's poses: the first straight above `from`, the last straight above `to`.
  std::vector<geometry::Pose> poses;
  /// Not ok: the first place whose need is out of reach, what stands there and that need.
  geometry::Vec3 short_at = geometry::Vec3::Zero();
  double short_height_m = 0.0, short_need_m = 0.0;
  bool short_unknown = false;  ///< part of what stands there was never seen
};

/// The way from the tcp at `from` (yaw `yaw_from`, joint state q) to above `to` (yaw `yaw_to`),
/// as seen in `memory`: points spec.step_m apart in x and y, the yaw turning evenly. Each is as
/// high as the carry height, or what the way under it wants where that is higher (unseen cells
/// as tall as the tallest thing seen, or as the rays that passed over them allow where that is
/// lower; what is held tilted), where the arm reaches that there,
/// else as high as it reaches; and never lower than what the way under it needs: the tallest
/// thing seen there (with something held, unseen cells as tall as the tallest thing seen) plus
/// the clearance below the fingers or what hangs from them. "Under a point" is the legs on both
/// sides of it, `radius_m` wide. Near the edge of the arm's reach the crossing is thus lower
/// than nearer the base, where the way allows it. With the fingers empty the two ends only rise
/// as high as the arm reaches there (no lower than `from` and `to`): the tcp goes straight up
/// and down at them. The tcp's straight line to every point, from the one before (to the first
/// from the tool as q holds it, leaning or not, where `from` is its tcp; else from upright at
/// `from`), keeps the arm on one IK branch: no joint of the first five turns more than
/// max_joint_step_rad between checks 2 cm apart. Where the arm does not reach a point's height
/// upright (far from its base), the tool leans its top toward the base by spec.tilts_rad in
/// turn: the wrist then comes nearer the base and the tcp reaches higher. A lean of t asks
/// radius_m * sin(t) more height (the gripper's, or what it holds, lowest edge comes lower)
/// and looks hang_m * sin(t) further out (what is held swings out). The way ends with the
/// straight line down to `to`, upright again, on the same branch.
Crossing crossWay(const robot::RobotModel& robot, const mapping::ElevationMemory& memory,
                  const CrossingSpec& spec, const geometry::Vec3& from, double yaw_from,
                  const geometry::Vec3& to, double yaw_to, const JointVector& q);

/// Whether turning the tool about its tcp from upright (at `yaw`) to `leaned` keeps the arm
/// clear of what `memory` holds: every collision sphere but the base's and the shoulder's, grown
/// by margin_m, above the tallest cell under it, at `checks` + 1 points of the turn (IK nearest
/// q on, on the elbow's side; false where one is out of reach). An unseen cell counts as high
/// as the rays over it allow, up to the tallest thing seen, as crossWay counts it: the top of
/// a thin wall is where the camera sees least.
bool turnClears(const robot::RobotModel& robot, const mapping::ElevationMemory& memory,
                double table_height_m, const geometry::Pose& leaned, double yaw, JointVector q,
                robot::RobotModel::ElbowSide elbow, int checks, double margin_m);

/// Whether the arm at `q` keeps clear of what `memory` holds: every collision sphere but the
/// base's and the shoulder's, grown by margin_m, above the tallest cell under it. With
/// `count_unseen`, an unseen cell counts as turnClears counts it; else only what was seen
/// counts (as a crossing counts it for the empty gripper).
bool armClears(const robot::RobotModel& robot, const mapping::ElevationMemory& memory,
               double table_height_m, const JointVector& q, double margin_m, bool count_unseen);
/// Whether the arm at `q` is a pose exploration can start from without going home first: on
/// the branch the engine's motions keep (the elbow and the wrist bend as at `home_q`) and its
/// camera looking down, no more than 45 degrees off the vertical, at a point of the
/// workspace's floor (table_height_m, within workspace_W's x and y).
bool looksAtWorkspace(const robot::RobotModel& robot, const JointVector& q,
                      const JointVector& home_q, const geometry::Aabb& workspace_W,
                      double table_height_m);

}  // namespace rfgrasp::engine
