#pragma once
// The grasp policy around the Q-network (no libtorch here): attention (RF or colour), the crop
// the network reads, the choice of the best pixel and rotation, and the GraspPolicy plugin class
// both grasp plugins export. Shared by grasp_rf_dqn, grasp_color_dqn and rfgrasp-train.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/vision/attention.hpp"
#include "core/vision/heightmap.hpp"
#include "plugins/dqn_core/arm_clearance.hpp"
#include "plugins/dqn_core/gripper_clearance.hpp"
#include "plugins/dqn_core/q_network.hpp"
#include "plugins/sdk/grasp_policy.hpp"
#include "plugins/sdk/grasp_set.hpp"

namespace rfgrasp::dqn {

enum class AttentionKind {
  kRf,     ///< RF-Grasp: mask and kernel at the tag's location, spread from its covariance
  kColor,  ///< Yang et al.: mask and kernel at the target colour's pixels when seen
};

struct PolicyParams {
  int crop_px = 224;          ///< network input: 0.448 m at 2 mm (VPG's workspace)
  double mask_side_m = 0.11;  ///< the RF binary mask's square (§V-B footnote 5)
  /// Where no grasp in that square clears the gripper, one in this wider square is decided (a
  /// neighbour in the way, to take away), on a crop grown to match; 0 (or no wider than
  /// mask_side_m): refuse instead.
  double declutter_mask_side_m = 0.22;
  double sigma_floor_m = 0.01;  ///< smallest kernel spread
  bool mask_inputs = true;      ///< zero the input outside the mask (the paper's crop)
  /// false: the crop is still centred on the target, but the network gets no mask or kernel and
  /// chooses anywhere in it (the attention ablation; Focus::attend).
  bool attention = true;
  /// tcp this far below the surface at the chosen pixel, and never lower (the cell's GraspSet)
  double grasp_depth_m = plugin::GraspSet{}.depth_m;
  double min_tcp_z_m = plugin::GraspSet{}.min_tcp_z_m;
  /// Drop grasps whose open fingers, gripper body or camera would hit what the heightmap shows
  /// (gripper_clearance.hpp), by this clearance.
  bool collision_check = true;
  double collision_clearance_m = 0.005;
  /// ... and grasps whose fingers would close on less than this along the closing direction
  /// (air, or a bin's rim: the smallest item is 3 cm across; gripper_clearance.hpp).
  double min_grip_width_m = 0.02;
  /// ... or, where nothing clears straight down, leaning the gripper about the closing
  /// direction by one of these (smallest first, either way; GraspDecision::tilt_rad): a wall
  /// beside the target passes under the leaning body and camera. Empty: straight down only.
  std::vector<double> leans_rad = plugin::GraspSet{}.leans_rad;
  /// A leaning grasp is checked over its whole approach, this far back along the tool's axis
  /// (the engine's approach_height_m; GripperFootprint::lean_approach_m).
  double lean_approach_m = GripperFootprint{}.lean_approach_m;
  /// ... and grasps on the wall of what holds the target (an open box around it): lifting it
  /// would carry the target away (container_check.hpp).
  bool container_check = true;
  /// Also drop grasps where the arm's wrist or forearm would meet what the heightmap shows on
  /// the way down (arm_clearance.hpp; needs the robot model of GraspContext).
  bool arm_check = true;
  ArmCheckOptions arm;
  /// Arm checks before the policy gives up (chooseAction): this many pixels straight down, and
  /// this many leaning grasps.
  int arm_check_pixels = 600;
  /// Grasps of the request's `failed` record are not chosen again: no candidate within this
  /// horizontal distance of one, while the surface there is within tried_change_m of what it
  /// was (where it moved, the scene changed and the place is worth another try). 0: the
  /// record is ignored.
  double tried_radius_m = 0.02;
  double tried_change_m = 0.01;
  int threads = 2;
  vision::ColorAttentionOptions color;
};

/// Where the policy attends: the crop's centre and the kernel's covariance.
struct Focus {
  geometry::Vec3 center_W = geometry::Vec3::Zero();
  geometry::Mat3 Sigma = geometry::Mat3::Identity();
  bool attend = true;  ///< false: no target information (mask and kernel all ones)
};

/// A state ready for the network: the crop, its mask and the network's input.
struct PreparedState {
  vision::Heightmaps crop;
  std::vector<std::uint8_t> mask;  ///< where grasps may be chosen
  /// [rotation][row][col]: kClear* bits of the wrist turns that clear the heightmap there
  /// (gripper_clearance.hpp; empty: not checked).
  std::vector<std::uint8_t> clear;
  QInput input;
};

/// Normalisation of the network's inputs (VPG's: ImageNet colour statistics; depth about
/// 1 cm +- 3 cm).
QInput makeInput(const vision::Heightmaps& crop, const std::vector<float>& kernel,
                 const std::vector<std::uint8_t>& mask, bool mask_inputs);

/// `maps` where a cell was not observed (known 0) and `surroundings` (another grid: the
/// request's GraspRequest::surroundings) saw it (known 1): what it saw there, not the fill.
/// What the latest views left out, a wall or a bin seen earlier in the task, stands there for
/// the arm's check (arm_clearance.hpp), whose links reach beyond the views; and the floor the
/// task saw behind a wall is floor, not the fill's slope down from the wall's top. maps itself
/// where surroundings is null or empty.
vision::Heightmaps withSurroundings(const vision::Heightmaps& maps,
                                    const vision::Heightmaps* surroundings);

/// Crops maps around the focus and builds mask, kernel and input.
Expected<PreparedState> prepareState(const vision::Heightmaps& maps, const Focus& focus,
                                     const PolicyParams& params);

/// Removes from the state's choices (mask and clearance) every pixel within
/// params.tried_radius_m of a tried grasp whose surface has not moved (see PolicyParams) and,
/// for an immovable one, what would not come up: the tallest thing between its open fingers
/// and the cells connected to it within tried_change_m of its height (a fixed bin's whole
/// rim, though the grasp closed on an item leaning on it), with the pixels beside them; and
/// for each rotation every candidate whose open fingers would straddle one of those cells.
/// Returns how many of `tried` were applied.
int excludeTried(PreparedState& state, const std::vector<plugin::TriedGrasp>& tried,
                 const PolicyParams& params);

/// The focus for a request: RF needs a seen tag (kInvalidArgument otherwise); colour uses the
/// target colour's pixels when seen, else no attention around the heightmap's centre.
Expected<Focus> focusFor(AttentionKind kind, const plugin::GraspRequest& request,
                         const PolicyParams& params);

struct Action {
  int rotation = 0, row = 0, col = 0;
  float q = 0.0f;
  /// Non-zero: the clearance bits (gripper_clearance.hpp) of a lean the grasp clears in too,
  /// taken instead of the state's (chooseAction, where the arm does not clear it upright).
  std::uint8_t lean_bits = 0;
};

/// The best pixel and rotation within the mask.
Action bestAction(const QMaps& maps, const std::vector<std::uint8_t>& mask);
/// The best action of a state: within its mask and, when the state was checked (state.clear),
/// among the grasps that clear the heightmap; q is -infinity when there is none.
Action bestAction(const QMaps& maps, const PreparedState& state);
/// The best action of a state (as bestAction) whose grasp the arm also reaches clear of the
/// heightmap: candidates in descending Q, each pixel checked once per way the tool's axis leans
/// (the links' place does not depend on the yaw about it): once straight down, and once for each
/// direction and angle of a leaning grasp (a tilt or a pitch, gripper_clearance.hpp); at most
/// params.arm_check_pixels checks straight down and as many leaning. A grasp that clears the
/// gripper straight down but not the arm is tried in each lean its gripper clears too
/// (LeaningClearance; Action::lean_bits). Without `arm` it is bestAction. q is -infinity when
/// none passes; `why` then says what stopped the last one.
Action chooseAction(const QMaps& maps, const PreparedState& state, const PolicyParams& params,
                    const ArmClearance* arm, std::string* why = nullptr);
/// max Q over the state's actions as bestAction chooses them (the future value of a state).
float maxQ(const QMaps& maps, const PreparedState& state);

/// The grasp an action stands for: pixel centre in x, y; z below the highest point of the
/// pixel's 3 x 3 neighbourhood by grasp_depth_m (at least min_tcp_z_m above the table); yaw of
/// the rotation, turned by pi when only that wrist turn keeps the camera clear.
plugin::GraspDecision toDecision(const PreparedState& state, const Action& action,
                                 const PolicyParams& params);

/// A canned problem: a flat table heightmap (0.6 x 0.6 m at 2 mm) with one block at
/// `block_center_W` of `block_size_m`, green on grey.
vision::Heightmaps cannedBlockMaps(const geometry::Vec3& block_center_W,
                                   const geometry::Vec3& block_size_m);

/// The GraspPolicy both plugins export, differing only in their attention.
/// Parameters (YAML mapping, all optional): weights (path; relative paths resolve in
/// GraspContext::data_dir; default "<plugin name>.pt"), crop_px, mask_side_m,
/// declutter_mask_side_m, sigma_floor_m,
/// mask_inputs, attention, grasp_depth_m, min_tcp_z_m, collision_check, collision_clearance_m,
/// min_grip_width_m, leans_rad, lean_approach_m, container_check, arm_check, arm_clearance_m,
/// arm_seed_q (the cell's home, 6 numbers), arm_column_m, arm_check_pixels, tried_radius_m,
/// tried_change_m, threads, color_min_pixels, color_max_chroma_distance.
class DqnGraspPolicy : public plugin::GraspPolicy {
 public:
  DqnGraspPolicy(AttentionKind kind, std::string default_weights);
  ~DqnGraspPolicy() override;

  Expected<void> configure(const plugin::GraspContext& context,
                           const std::string& params_yaml) override;
  /// In-process use (rfgrasp-train's evaluation): parameters and network given directly.
  void configure(const plugin::GraspContext& context, const PolicyParams& params, QNetwork network);
  Expected<plugin::GraspDecision> decide(const plugin::GraspRequest& request) override;
  Expected<void> selfTest() override;

  [[nodiscard]] const PolicyParams& params() const { return params_; }

 private:
  AttentionKind kind_;
  std::string default_weights_;
  PolicyParams params_;
  std::shared_ptr<const robot::RobotModel> robot_;
  std::optional<QNetwork> net_;
};

}  // namespace rfgrasp::dqn
