#pragma once
// The Planner plugin interface: one receding-horizon step of RF-visual servoing (paper §IV).
// A plan is a pure function of its request: the plugin never commands hardware, and the same
// request with the same seed gives the same result.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/belief/world_snapshot.hpp"
#include "core/common/error.hpp"
#include "core/geometry/joints.hpp"
#include "core/robot/robot_model.hpp"

namespace rfgrasp::plugin {

/// What a planner gets once, at configuration.
struct PlannerContext {
  std::shared_ptr<const robot::RobotModel> robot;  ///< FK, Jacobian, limits, camera pose
  double step_duration_s = 0.5;  ///< time the engine gives each horizon step when executing
  std::uint64_t seed = 0;
};

struct PlanRequest {
  const belief::WorldSnapshot* snapshot = nullptr;
  int episode_step = 0;     ///< replans so far in this episode (weights may grow with it)
  double explored_m = 0.0;  ///< end-effector distance travelled so far
  double time_budget_s = 2.0;
  /// Pixels of the target's colour in the latest frame (-1 when not computed); the colour-only
  /// baseline stops on it.
  int target_color_pixels = -1;
  const std::atomic<bool>* cancel = nullptr;
};

enum class PlanOutcome {
  kStep,                ///< waypoints to execute; replan afterwards
  kTerminated,          ///< stop servoing: see termination
  kInfeasible,          ///< no trajectory satisfies the constraints
  kNoProgress,          ///< the solver could not improve on standing still
  kTimeBudgetExceeded,  ///< waypoints hold the best trajectory found in time (may be empty)
  kCanceled,
  /// The call itself failed (the host's guard: the plugin threw, ran past its budget, or its
  /// slot is unhealthy); message says which. The engine fails the task with it.
  kFailed,
};

enum class Termination {
  kNone,
  kCovarianceConverged,  ///< tr(Σ^1) < ρ_Σ (paper Eq. 2)
  kTagVisible,           ///< seen fraction around p_W > ρ_v (paper Eq. 2)
  kTargetColorSeen,      ///< baseline: more than N pixels of the target's colour
};

const char* toString(PlanOutcome outcome);
const char* toString(Termination termination);

struct PlanResult {
  PlanOutcome outcome = PlanOutcome::kNoProgress;
  Termination termination = Termination::kNone;
  /// q_1 .. q_T (q_0 is the snapshot's q); each step within the velocity limits over
  /// step_duration_s, u_T = 0 (the last two equal).
  std::vector<JointVector> waypoints;
  double cost = 0.0;
  int iterations = 0;
  double solve_time_s = 0.0;
  std::string message;  ///< why, for logs and task events
};

class Planner {
 public:
  virtual ~Planner() = default;
  /// Applies parameters (YAML or JSON text; JSON is YAML). Unknown keys and bad values are
  /// errors naming the key.
  virtual Expected<void> configure(const PlannerContext& context,
                                   const std::string& params_yaml) = 0;
  virtual PlanResult plan(const PlanRequest& request) = 0;
  /// Plans on a canned problem and checks the answer; run by the host before a swap.
  virtual Expected<void> selfTest() = 0;
};

inline const char* toString(PlanOutcome outcome) {
  switch (outcome) {
    case PlanOutcome::kStep:
      return "step";
    case PlanOutcome::kTerminated:
      return "terminated";
    case PlanOutcome::kInfeasible:
      return "infeasible";
    case PlanOutcome::kNoProgress:
      return "no_progress";
    case PlanOutcome::kTimeBudgetExceeded:
      return "time_budget_exceeded";
    case PlanOutcome::kCanceled:
      return "canceled";
    case PlanOutcome::kFailed:
      return "failed";
  }
  return "unknown";
}

inline const char* toString(Termination termination) {
  switch (termination) {
    case Termination::kNone:
      return "none";
    case Termination::kCovarianceConverged:
      return "covariance_converged";
    case Termination::kTagVisible:
      return "tag_visible";
    case Termination::kTargetColorSeen:
      return "target_color_seen";
  }
  return "unknown";
}

}  // namespace rfgrasp::plugin
