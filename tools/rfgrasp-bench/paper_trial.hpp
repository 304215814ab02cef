#pragma once
// One trial of the paper's evaluation (§VI–VII): a seeded scene on the simulated cell, one
// system (RF-Grasp: planner_rf_gbsp + grasp_rf_dqn; the baseline: planner_gbsp +
// grasp_color_dqn with the target's colour), one task through the daemon's own composition
// (daemon::buildCell) and engine, and the paper's metrics from the engine's report.

#include <cstdint>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/config/cell_config.hpp"
#include "core/engine/task.hpp"
#include "core/robot/robot_model.hpp"
#include "sim/scene/generator.hpp"
#include "sim/scene/scene.hpp"

namespace rfgrasp::sim {
struct GroundTruth;
}  // namespace rfgrasp::sim

namespace rfgrasp::bench {

enum class System { kRfGrasp, kBaseline };
const char* toString(System system);     ///< "rf_grasp", "baseline"
const char* displayName(System system);  ///< "RF-Grasp", "Baseline"

struct TrialSpec {
  int index = 0;
  std::string suite;     ///< "table1", "generalized" or "scenarios"
  std::string scenario;  ///< "M=3 N=10", "under_cover", "two_boxes", "sort", or a file's stem
  int m = -1;            ///< table1: occluders
  int n = 0;             ///< table1: objects
  std::uint64_t seed = 0;
  System system = System::kRfGrasp;
  sim::ScenarioKind kind = sim::ScenarioKind::kOcclusion;
  sim::TargetOcclusion occlusion = sim::TargetOcclusion::kPartial;
  /// table1: the target in any occluded region (the paper's §VI-A) or in the one in view.
  sim::TargetRegion target_region = sim::TargetRegion::kAnyOccluded;
  std::string scenario_file;  ///< --scenarios: the file (kind and seed unused)
};

struct TrialResult {
  TrialSpec spec;
  bool skipped = false;  ///< not run (the fairness rule: no baseline on fully hidden targets)
  std::string skip_reason;
  bool succeeded = false;  ///< completion: the task's target(s) grasped and placed within limits
  std::string state;       ///< the engine's final task state, or "crashed" / "timeout" / "error"
  std::string failure_reason;
  double traveled_m = 0.0;              ///< end-effector path over the whole task
  double traveled_until_grasp_m = 0.0;  ///< the paper's metric: until the target was grasped
  double exploration_m = 0.0;
  engine::TravelBreakdown until_grasp;  ///< traveled_until_grasp_m by what the arm was doing
  int grasp_attempts = 0;
  int grasp_successes = 0;  ///< grasps verified by RF to hold the task's item(s)
  int grasps_lifted = 0;    ///< grasps that held anything (the paper's successful grasps)
  bool explored = false;    ///< exploration ended and grasping began (the efficiency's trials)
  int targets = 0;          ///< items the task is about (sort: all of the class)
  int targets_placed = 0;   ///< as the task reported
  int targets_in_bin = 0;   ///< as the simulator has them when the task ends
  /// How far the best grasp of the target (the least so over a sort's targets) can keep the
  /// arm from the scene's fixed occluders and bins (sim::objectFixedClearance); empty where
  /// no grasp of it is in reach or the trial ended before its scene was built.
  std::optional<double> target_clearance_m;
  double wall_s = 0.0;
};

/// What every trial shares: the cell config the daemon would run and the robot model.
struct TrialEnvironment {
  config::CellConfig cell;
  std::shared_ptr<const robot::RobotModel> robot;
  std::string work_dir;  ///< scratch for this trial (plugin copies, a sort catalog)
};

/// The trial's scene: generated from (kind, M, N, occlusion, seed), or the scenario file.
Expected<sim::Scene> trialScene(const TrialSpec& spec, const TrialEnvironment& env);

/// Where the simulator has a task's targets when it ends: how many lie in `bin` (over its
/// footprint, from its floor up to 25 cm above its rim, for one still falling), and where the
/// first of the others is (empty when all are in).
struct InBin {
  int count = 0;
  std::string outside;
};
InBin targetsInBin(const sim::Occluder& bin, const sim::GroundTruth& truth,
                   const std::vector<std::string>& names);

/// Runs one trial in this process (the benchmark runs each in a child process, so that a crash
/// or an overrun is recorded as that trial's failure). Errors of set-up are failures with
/// their message, never exceptions.
TrialResult runTrial(const TrialSpec& spec, const TrialEnvironment& env);

nlohmann::json toJson(const TrialResult& result);
Expected<TrialResult> trialFromJson(const nlohmann::json& j);

}  // namespace rfgrasp::bench
