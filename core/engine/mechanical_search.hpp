#pragma once
// Mechanical search (paper Fig. 3) on the core/hw interfaces: localize the tag by RF → servo the
// arm with the planner plugin until it stops (Eq. 2) → grasp with the grasp policy → verify with
// RF that the tag moves with the gripper → place in the bin; a failed grasp, or a grasp of
// another item (set aside, never into the target bin), leads to another attempt, up to the
// task's limits (10 grasps, 5 m of exploration by default) after which the task fails with a
// reason. The engine is the only thing that commands hardware; planners and policies are pure
// functions of what it gives them. Progress goes to the TaskObserver as phases and typed events
// (events.hpp), times come from the injected Clock; the phases' code is in the files run.hpp
// lists.

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "core/common/clock.hpp"
#include "core/engine/task.hpp"
#include "core/hw/interfaces.hpp"
#include "core/mapping/world_map.hpp"
#include "core/rf/catalog.hpp"
#include "core/rf/localizer.hpp"
#include "core/rf/locate.hpp"
#include "core/robot/robot_model.hpp"
#include "core/vision/color_match.hpp"
#include "plugins/sdk/grasp_policy.hpp"
#include "plugins/sdk/planner.hpp"

namespace rfgrasp::engine {

struct Devices {
  hw::Arm& arm;
  hw::Gripper& gripper;
  hw::Camera& camera;
  hw::RfReader& reader;
};

struct EngineConfig {
  JointVector home_q = JointVector::Zero();
  geometry::Aabb workspace_W{{0.25, -0.6, 0.0}, {1.05, 0.6, 0.4}};
  double table_height_m = 0.0;
  mapping::MapConfig map;

  // RF. The band is narrow, so a centimetre fix needs about a thousand reads of the tag: reads
  // are gathered in cycles until a window holds enough, and a fix that is not confident gets
  // more windows (no reads of the tag within the first: not in the cell).
  rf::ReadPlan localize{.cycle_s = 1.0};
  rf::GraspVerificationConfig verification;
  int verification_cycles = 3;  ///< read cycles during the lift (at 0, 6, 12 cm)
  double verification_step_m = 0.06;
  double verification_cycle_s = 1.0;

  // Motion.
  double velocity_fraction = 0.5;  ///< of the joint velocity limits for point-to-point moves
  double step_duration_s = 0.5;    ///< per planner waypoint
  int max_servo_steps = 40;        ///< replans per exploration before grasping anyway
  /// Receding horizon: how many of a plan's waypoints are executed before the next replan
  /// (0: the whole plan).
  int servo_waypoints_per_plan = 1;
  double approach_height_m = 0.12;  ///< pre-grasp height above the grasp point
  double lift_height_m = 0.25;      ///< tcp height after a grasp
  /// Tcp height while carrying an item to a bin or aside: above the tallest occluder a cell holds
  /// (35 cm) with an item hanging below the fingers (lower where the arm cannot reach it).
  double carry_height_m = 0.45;
  /// Before each grasp decision the camera looks straight down on the target from this height
  /// above the table, the view the grasp policies are trained on (rfgrasp-train's cell: 0.6 m),
  /// lower where the arm cannot reach it; after each refusal the next view turns a quarter turn
  /// about the target and looks down from 8 cm beside it. 0: decide from wherever exploration
  /// ended.
  double grasp_view_height_m = 0.6;
  /// A grasp the policy decides this far (horizontally) from where the camera looked down is
  /// looked at again before it is made: the camera goes straight above it (as for the grasp
  /// view), and the policy decides again from that frame with the others. Far off the view,
  /// cells are seen at a slant or not at all (beside walls, in their shadows, past the field
  /// of view): on Table I's tuning seeds 5000..5509, grasps 15 cm or more off the view's centre
  /// hit something on the way down 31-46% of the time, those within 5 cm 3% and those 5-15 cm
  /// off 9-13% (where a second look found more reasons to refuse than grasps it saved). 0: never.
  double grasp_site_view_m = 0.15;
  /// Protective stops (never an e-stop or another fault) per task that the arm backs out of and
  /// the task goes on from: the fault is reset, the arm goes back the way it came, the task
  /// takes the motion as one that did not get there (exploration ends, a view or a grasp is
  /// passed over, a carry is planned again) and says so (task.contact). Contact during a grasp's
  /// descent or lift is a failed attempt and does not count. 0: every other protective stop
  /// ends the task as a cell fault.
  int contact_recoveries = 2;
  double grip_force_n = 60.0;
  double grip_speed_m_s = 0.1;

  // Places.
  std::map<std::string, geometry::Vec3> bins;  ///< name -> drop point (tcp) above the bin
  std::string default_bin;
  /// Where other items go: the configured place (kept clear by the cell's layout) or, with
  /// set_aside_nearest, the free spot nearest the grasp that the camera saw whole, the place
  /// among them (either way at least 25 cm from the target, off the bins, and only where the
  /// carry has a way over within the arm's reach).
  geometry::Vec3 set_aside_p_W = geometry::Vec3(0.35, -0.5, 0.0);
  bool set_aside_nearest = true;

  /// Colour-attention baselines only: the target's colour (linear RGB) and what matches it
  /// (vision::ColorMatch, as the policy's attention has it): the planner stops on the count of
  /// such pixels, the grasp view looks where they are.
  std::optional<geometry::Vec3> target_color;
  vision::ColorMatchOptions target_color_match;

  /// What finds the target and tells it was lifted.
  /// - kRf: RF-Grasp. The tag's fix guides the planner, the grasp and the set-aside spot, RF
  ///   read during the lift tells what rose, a placed tag is located where it was put.
  /// - kColor: the paper's baseline (§VI), with nothing from RF in its run (needs target_color;
  ///   retrieve tasks only, the EPC naming the item for the record). No fix: the planner
  ///   explores the occluded regions alone, and its stop test counts the colour's pixels. The
  ///   first grasp is decided where exploration stopped; only after a refusal or an empty lift
  ///   does the grasp view look down on where the colour was seen. A lift holds the target when
  ///   color_held_pixels of its colour show in what the fingers hold. Set-aside spots keep away
  ///   from where the colour was seen. A drop into the bin is not checked.
  enum class Guidance { kRf, kColor };
  Guidance guidance = Guidance::kRf;
  /// kColor: pixels of the target's colour in the held volume that tell it is held. Held under
  /// the wrist camera an item 3 cm across fills thousands of pixels; a neighbour's edge at the
  /// fingers' side of a lifted other item, tens.
  int color_held_pixels = 300;
};

/// Instances for one call each; the plugin slots' acquire() (so a hot swap drains).
using PlannerProvider = std::function<std::shared_ptr<plugin::Planner>()>;
using GraspPolicyProvider = std::function<std::shared_ptr<plugin::GraspPolicy>()>;

/// Measures the antennas' offsets and the reflection from reference tags at known places (an
/// installation step: read for `read_s`, fit them with `model`). Errors name what failed.
Expected<rf::AntennaCalibration> measureRfCalibration(hw::RfReader& reader,
                                                      std::span<const rf::ReferenceTag> references,
                                                      const rf::LocalizerConfig& model,
                                                      double read_s = 6.0);

/// measureRfCalibration, then the localizer takes it.
Expected<void> calibrateRf(hw::RfReader& reader, std::span<const rf::ReferenceTag> references,
                           rf::Localizer& localizer, double read_s = 6.0);

class MechanicalSearch final : public TaskRunner {
 public:
  MechanicalSearch(Devices devices, std::shared_ptr<const robot::RobotModel> robot,
                   rf::Localizer localizer, rf::ClassCatalog catalog, EngineConfig config,
                   PlannerProvider planner, GraspPolicyProvider grasp_policy,
                   Clock clock = steadyClock());

  TaskReport run(const TaskSpec& spec, TaskObserver& observer,
                 const std::atomic<bool>& cancel) override;

  /// The state of one task run and the phases' steps (run.hpp, the engine's inside).
  struct Run;

 private:
  Devices dev_;
  std::shared_ptr<const robot::RobotModel> robot_;
  rf::Localizer localizer_;
  rf::ClassCatalog catalog_;
  EngineConfig config_;
  PlannerProvider planner_;
  GraspPolicyProvider grasp_policy_;
  Clock clock_;  ///< the phases' times
};

}  // namespace rfgrasp::engine
