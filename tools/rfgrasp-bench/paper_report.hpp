#pragma once
// The paper's metrics over trial results (§VI "Evaluation Metrics"), and the files the paper
// benchmark writes: results.json, table1.md (Table I's layout, the paper's numbers beside ours)
// and fig6.png (Fig. 6: traveled distance per M with error bars, both systems).

#include <array>
#include <cstdint>
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tools/rfgrasp-bench/paper_trial.hpp"

namespace rfgrasp::bench {

/// One (suite, scenario, system) cell of the tables.
struct ScenarioSummary {
  std::string suite, scenario;
  System system = System::kRfGrasp;
  int m = -1;
  int trials = 0;     ///< run (skipped ones are not counted)
  int completed = 0;  ///< target(s) grasped and placed within the limits
  int skipped = 0;
  /// Traveled distance until the target was grasped, over completed trials (Fig. 6).
  double traveled_mean_m = 0.0, traveled_std_m = 0.0;
  engine::TravelBreakdown traveled_parts_mean_m;  ///< where traveled_mean_m went
  double wall_mean_s = 0.0;
};

struct SystemSummary {
  System system = System::kRfGrasp;
  int trials = 0, completed = 0;
  /// Successful grasps / all grasps over the trials whose exploration succeeded (§VI). A
  /// successful grasp lifts an item, as in the grasping literature the paper follows (removing
  /// what lies on the target is part of the task); target_grasps counts those that lifted the
  /// task's item, verified by RF.
  int grasps = 0, successful_grasps = 0, target_grasps = 0;
  double grasp_efficiency = 0.0;
};

/// The targets, each with what was measured.
struct TargetCheck {
  std::string name;
  bool met = false;
  bool applicable = true;  ///< false when the run did not include what it needs
  std::string detail;
};

/// Traveled distance over the table1 scenes (same M and seed) that both systems completed:
/// each system's mean over completed trials compares different scenes where one system
/// completes only the easier ones. The exploring part (TravelBreakdown::exploring_m) is the
/// only one the RF guidance of the planner changes; the rest is the grasping, through the
/// same engine.
struct PairedDistance {
  int m = 0;
  int pairs = 0;
  double rf_grasp_mean_m = 0.0, baseline_mean_m = 0.0;
  double rf_grasp_exploring_m = 0.0, baseline_exploring_m = 0.0;  ///< means, as above
};

/// A trial that did not complete, as the report lists it.
struct FailedTrial {
  std::string suite, scenario;
  System system = System::kRfGrasp;
  std::uint64_t seed = 0;
  int attempts = 0;
  std::string state, reason;
  std::optional<double> target_clearance_m;  ///< TrialResult::target_clearance_m
};

/// Table I trials of one system by how much room the scene leaves a grasp of the target: the
/// target's clearance from the fixed bodies (TrialResult::target_clearance_m) in
/// [from_m, to_m); or, with measured false, the trials that have none on record (no grasp in
/// reach, or the trial ended before its scene was built).
struct ClearanceBand {
  double from_m = 0.0, to_m = 0.0;
  System system = System::kRfGrasp;
  int trials = 0, completed = 0;
  bool measured = true;
};

/// The bands' edges: no grasp clear of the fixed bodies at all, then under 1 cm, 1-2 cm,
/// 2-5 cm and 5 cm or more (objectFixedClearance's cap).
inline constexpr std::array<double, 6> kClearanceEdges_m = {-1e9, 0.0, 0.01, 0.02, 0.05, 1e9};

struct PaperSummary {
  std::vector<ScenarioSummary> scenarios;   ///< in first-seen order of the trials
  std::vector<PairedDistance> paired;       ///< by M, those with at least one pair
  std::map<System, SystemSummary> systems;  ///< table1 trials only
  std::vector<TargetCheck> targets;
  std::vector<FailedTrial> failed;       ///< in the trials' order
  std::vector<ClearanceBand> clearance;  ///< table1, per system, the bands that hold trials
  double wall_total_s = 0.0;
};

/// Sample standard deviation (n - 1); 0 for fewer than two values.
double sampleStd(const std::vector<double>& v, double mean);

PaperSummary summarize(const std::vector<TrialResult>& results, double wall_total_s);

nlohmann::json toJson(const PaperSummary& summary);
/// Table I's layout with the paper's rows beside ours, then traveled distance (Fig. 6's data),
/// grasp efficiency, the generalized tasks, completion by the room the scenes leave a grasp,
/// the failed trials and the targets.
std::string table1Markdown(const PaperSummary& summary);
/// Fig. 6: mean traveled distance until grasp per M, both systems, standard deviation bars.
Expected<void> writeFig6Png(const PaperSummary& summary, const std::string& path);

}  // namespace rfgrasp::bench
