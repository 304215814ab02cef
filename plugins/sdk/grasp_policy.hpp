#pragma once
// The GraspPolicy plugin interface: choose one grasp from heightmaps of the workspace (paper
// §V). Pure: the policy never commands hardware; the engine executes and verifies the grasp.

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/belief/world_snapshot.hpp"
#include "core/common/error.hpp"
#include "core/robot/robot_model.hpp"
#include "core/vision/heightmap.hpp"

namespace rfgrasp::plugin {

struct GraspContext {
  std::shared_ptr<const robot::RobotModel> robot;
  std::string data_dir;  ///< where the policy's weights live (plugin-relative paths resolve here)
  std::uint64_t seed = 0;
};

/// A grasp executed earlier in the same task that got nothing out: the fingers closed on air,
/// on something that would not rise (a fixed bin's wall), on something that rose with the
/// target in or under it (and was put back), or the approach was refused. The scene did not
/// change there, so the same choice would fail the same way again.
struct TriedGrasp {
  geometry::Vec3 p_W = geometry::Vec3::Zero();  ///< the tcp of the grasp as decided
  double yaw_rad = 0.0;
  /// What the fingers closed on is not to be lifted from anywhere on the same surface: it
  /// would not rise (the lift was stopped: it is fixed), or it rose carrying the task's target
  /// (the box the target lies in: lifting it takes the target away).
  bool immovable = false;
};

struct GraspRequest {
  const vision::Heightmaps* maps = nullptr;
  /// This task's grasps that got nothing out, oldest first (the engine keeps the record; when a
  /// grasp lifts something it drops all but the immovable ones, since what is fixed stays
  /// fixed and a container stays one). Policies should not choose them again.
  std::vector<TriedGrasp> failed;
  /// What this task has seen of the table beyond the latest views (optional): height_m per
  /// cell above the table and `known` 1 where a frame saw it (the engine's elevation memory,
  /// on a grid of its own). Clearance checks may use it where `maps` observed nothing: a wall
  /// out of the latest views is still there.
  const vision::Heightmaps* surroundings = nullptr;
  belief::TagBelief tag;  ///< the RF target (RF policies use it)
  /// The target's colour (linear RGB in [0, 1]) for colour-attention baselines.
  std::optional<geometry::Vec3> target_color;
  double gripper_max_width_m = 0.085;
  const std::atomic<bool>* cancel = nullptr;
};

/// A grasp from above: the tcp at p_W, pointing down (R = Rz(yaw_rad) Rx(pi)), so the fingers
/// close along the tcp's y axis, which is at yaw_rad + pi/2 about world z; leaning by tilt_rad
/// about that axis, which tips the top of the tool toward the tcp's -x for a positive tilt, and
/// then by pitch_rad about the tcp's x axis, which tips it toward the tcp's +y (R Ry(tilt_rad)
/// Rx(pitch_rad), geometry::graspPose). A tilt lets the gripper's body and camera pass above a
/// wall beside what the fingers close on; a pitch lifts the far end of the camera over a wall
/// ahead of it (at the bottom of a bin). The engine approaches and retreats along the tool's
/// axis and lifts straight up; it refuses a tool axis more than kMaxGraspTilt_rad from the
/// vertical (geometry::leanAngle).
struct GraspDecision {
  geometry::Vec3 p_W = geometry::Vec3::Zero();
  double yaw_rad = 0.0;
  double q_value = 0.0;  ///< the policy's value of this action
  int rotation_index = 0;
  int row = 0, col = 0;   ///< heightmap pixel
  double tilt_rad = 0.0;  ///< 0 (with pitch_rad 0): straight down
  double pitch_rad = 0.0;
};

/// The largest lean of a GraspDecision the engine executes: its tool axis's angle from the
/// vertical.
inline constexpr double kMaxGraspTilt_rad = 0.6;

class GraspPolicy {
 public:
  virtual ~GraspPolicy() = default;
  virtual Expected<void> configure(const GraspContext& context, const std::string& params_yaml) = 0;
  /// kInvalidArgument for a request it cannot use (no heightmaps, no target).
  virtual Expected<GraspDecision> decide(const GraspRequest& request) = 0;
  virtual Expected<void> selfTest() = 0;
};

}  // namespace rfgrasp::plugin
