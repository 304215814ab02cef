#pragma once
// One simulated grasping cell for training and evaluation: a scene in the Bullet world, a
// top-down RGB-D view above the pile rendered by Embree, heightmaps from it, and top-down grasps
// executed by the arm (over the top to above the grasp, descend, close, lift), the way the
// engine executes them. What got grasped is the
// simulator's ground truth (World::heldGroup); the held item is then taken out of the scene.

#include <memory>
#include <optional>
#include <random>
#include <string>

#include "core/common/error.hpp"
#include "core/geometry/top_down.hpp"
#include "core/robot/robot_model.hpp"
#include "core/vision/heightmap.hpp"
#include "plugins/sdk/grasp_policy.hpp"
#include "sim/render/renderer.hpp"
#include "sim/scene/scene.hpp"
#include "sim/world/world.hpp"

namespace rfgrasp::sim {

struct GraspCellOptions {
  double camera_height_m = 0.6;  ///< above the table, looking straight down
  double approach_height_m = 0.15;
  double lift_height_m = 0.25;
  /// Grasps are approached over the top, as the engine's carryTo does: up to this tcp height
  /// (or the highest reachable below it), across, then down.
  double carry_height_m = 0.45;
  double gripper_force_n = 40.0;
  double speed_fraction = 0.5;  ///< of the joint velocity limits
  int heightmap_px = 320;       ///< square heightmap around the camera (2 mm)
  bool render_noise = true;
};

struct GraspOutcome {
  std::optional<std::string> held;  ///< the group the gripper lifted
  bool target = false;              ///< it was the scene's target
  bool faulted = false;             ///< protective stop or unreachable
  bool lift_blocked = false;        ///< the fingers closed but the lift did not complete
  double reward = 0.0;              ///< the paper's spatio-temporal reward
  std::string note;
};

/// The paper's reward (§V-B): 1 for the target; min(rho / |p - g|, 1) for another item, with p
/// the target's position and g the grasp point; 0 for nothing.
double graspReward(bool held_something, bool held_target, const geometry::Vec3& p_target_W,
                   const geometry::Vec3& g_W, double rho_m = 0.007);

/// The top-down grasp pose of a GraspDecision, the one the engine executes
/// (core/geometry/top_down.hpp): the fingers close along the tcp's y axis, so yaw 0 closes them
/// along world +-y.
using geometry::topDownPose;

class SimGraspCell {
 public:
  static Expected<std::unique_ptr<SimGraspCell>> create(
      sim::Scene scene, std::shared_ptr<const robot::RobotModel> robot,
      const GraspCellOptions& options, std::uint64_t seed);
  ~SimGraspCell();

  /// Heightmaps centred on `center_W` (x, y) from one frame taken straight down from
  /// `camera_shift_W` (x, y) beside it (the engine's view after a refusal looks past another
  /// side of the walls around the target).
  Expected<vision::Heightmaps> observe(
      const geometry::Vec3& center_W,
      const geometry::Vec3& camera_shift_W = geometry::Vec3::Zero());
  /// Executes a top-down grasp, scores it, then removes what was lifted (the world is rebuilt
  /// from the objects' current poses).
  Expected<GraspOutcome> execute(const plugin::GraspDecision& grasp);

  /// The target's position now; empty once it has been removed.
  [[nodiscard]] std::optional<geometry::Vec3> targetPosition() const;
  [[nodiscard]] bool targetRemoved() const { return target_removed_; }
  /// True when the scene could not go on (the world could not be rebuilt after a grasp).
  [[nodiscard]] bool ended() const { return broken_ || target_removed_ || scene_.objects.empty(); }
  [[nodiscard]] int objectCount() const { return static_cast<int>(scene_.objects.size()); }
  [[nodiscard]] const sim::Scene& scene() const { return scene_; }

 private:
  SimGraspCell() = default;
  Expected<void> rebuild(const std::optional<std::string>& remove);
  Expected<bool> moveTo(const geometry::Pose& T_W_E);
  /// Up to the carry height, across, and down to T_W_E (top-down, at `yaw_rad`).
  Expected<bool> carryTo(const geometry::Vec3& p_W, double yaw_rad);

  sim::Scene scene_;
  std::string target_;
  bool target_removed_ = false;
  bool broken_ = false;
  std::shared_ptr<const robot::RobotModel> robot_;
  GraspCellOptions options_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<sim::Renderer> renderer_;
  std::mt19937_64 rng_;
};

}  // namespace rfgrasp::sim
