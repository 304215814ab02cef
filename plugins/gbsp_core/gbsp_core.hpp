#pragma once
// Gaussian belief-space planning (GBSP, Kahn et al. ICRA 2015) as RF-Grasp uses it (paper §IV):
// the optimisation shared by the planner_rf_gbsp and planner_gbsp plugins (target
// rfgrasp_gbsp_core). Ipopt stays inside gbsp_solver.cpp; this header is Eigen and std only.
//
// Problem over a horizon T (paper Eq. 1 and the program after it):
//   decision variables  u_0 .. u_{T-1} ∈ R^6 (joint increments), u_T = 0 structurally
//   dynamics            q_{t+1} = q_t + u_t, q_0 = the snapshot's q
//   belief              Σ_t^m = EKF(Σ_{t-1}^m, δ(q_t, x^m))   t = 1..T (core/belief model)
//   cost                Σ_{t=0}^{T-1} α‖u_t‖² + Σ_{t=1}^{T} Σ_m β_t^m tr(Σ_t^m)
//   constraints (t=1..T) joint limits on q_t; |u_t| ≤ max_step (velocity limit × fraction ×
//                       step duration, as variable bounds); for the camera origin and the tcp:
//                       clearance ≥ margin, x/y inside the table area ± margin,
//                       table + margin ≤ z ≤ z_max.
// Gradients are analytic: dδ/dq through the active signed-distance term, the camera Jacobian
// and the EKF recursion differentiated in forward mode over δ_1..δ_T (r_hit of the occluder
// term held constant, as in Kahn et al.). gbsp_core_test checks them against central
// differences.

#include <atomic>
#include <chrono>
#include <limits>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/belief/observation_model.hpp"
#include "core/belief/world_snapshot.hpp"
#include "core/config/yaml_reader.hpp"
#include "core/robot/robot_model.hpp"
#include "plugins/sdk/planner.hpp"

namespace rfgrasp::gbsp {

/// Parameters both plugins read (YAML keys are the member names).
struct GbspParams {
  int horizon = 5;                     ///< T, free increments per plan (1..10)
  double alpha = 0.1;                  ///< α of Eq. 1, per rad² of ‖u_t‖²
  double sigma_obs_m = 0.02;           ///< observation noise σ_obs (core/belief)
  double sigmoid_slope_per_m = 100.0;  ///< visibility gate slope a (core/belief)
  double velocity_fraction = 0.3;      ///< of each joint's velocity limit, per step
  double clearance_margin_m = 0.04;    ///< camera/tcp distance to occupied voxels
  double table_margin_m = 0.05;        ///< camera/tcp height above the table top
  double workspace_margin_m = 0.15;    ///< camera/tcp x/y may leave the table area by this
  double z_max_m = 0.9;                ///< camera/tcp height limit
  double seed_standoff_m = 0.35;       ///< seed: camera this far above its target point
  double seed_step_m = 0.12;           ///< seed: longest Cartesian step per horizon step
  int max_iterations = 60;             ///< Ipopt iterations per plan
  double tolerance = 1e-5;             ///< Ipopt's (scaled) convergence tolerance
  double time_budget_s = 0.8;          ///< cap on a plan's time (the request's budget may cut it)
  double min_improvement = 1e-3;       ///< relative cost decrease over standing still for a step
};

/// Reads the shared keys into `params` (defaults: its current values).
void readCommonParams(config::MapReader& reader, GbspParams& params);

/// Signed distance of paper/Kahn's truncated frustum (core/belief's definition, same value) and
/// its gradient with respect to x_C.
double signedDistanceWithGradient(const belief::Frustum& frustum, const geometry::Vec3& x_C,
                                  double r_hit, geometry::Vec3* gradient_C);

/// One horizon's problem: evaluation of cost, gradient, constraints and their Jacobian.
/// core/belief's observation model without the sideways shadow search: the form whose gradient
/// HorizonProblem computes analytically.
inline belief::ObservationModel depthBehindOccluderModel() {
  belief::ObservationModel m;
  m.shadow.enabled = false;
  return m;
}

class HorizonProblem {
 public:
  static constexpr int kRowsPerStep = 14;  ///< 6 joint rows, 4 camera rows, 4 tcp rows

  struct Setup {
    const robot::RobotModel* robot = nullptr;
    const belief::WorldSnapshot* snapshot = nullptr;
    belief::Frustum frustum;
    /// The cost and its analytic gradient use core/belief's model in its "depth behind the
    /// occluder" form, so the sideways shadow search is off here (see observation_model.hpp).
    belief::ObservationModel observation = depthBehindOccluderModel();
    int horizon = 5;
    double alpha = 0.1;
    /// β_t^m for t = 1..T: beta[t-1][m], one entry per snapshot region.
    std::vector<std::vector<double>> beta;
    JointVector max_step_rad = JointVector::Constant(0.1);
    double clearance_margin_m = 0.04;
    double table_margin_m = 0.05;
    double workspace_margin_m = 0.15;
    double z_max_m = 0.9;
  };

  explicit HorizonProblem(Setup setup);

  [[nodiscard]] int numVariables() const { return kArmDof * setup_.horizon; }
  [[nodiscard]] int numConstraints() const { return kRowsPerStep * setup_.horizon; }
  [[nodiscard]] const Setup& setup() const { return setup_; }

  /// Eq. 1 along the trajectory of u (numVariables() entries); gradient when not empty.
  double cost(std::span<const double> u, std::span<double> gradient = {}) const;
  /// Constraint values g (numConstraints()), their bounds, and the Jacobian's nonzeros in the
  /// order of jacobianStructure(): waypoint t's rows depend on u_0 .. u_{t-1}.
  void constraints(std::span<const double> u, std::span<double> g,
                   std::span<double> jacobian_values = {}) const;
  void constraintBounds(std::span<double> lower, std::span<double> upper) const;
  void variableBounds(std::span<double> lower, std::span<double> upper) const;
  [[nodiscard]] int jacobianNonzeros() const;
  void jacobianStructure(std::span<int> rows, std::span<int> cols) const;

  /// Largest bound violation of u (variables and constraints), 0 when feasible.
  [[nodiscard]] double maxViolation(std::span<const double> u) const;
  /// q_1 .. q_T.
  [[nodiscard]] std::vector<JointVector> jointPath(std::span<const double> u) const;
  /// tr(Σ_T^m) for every region after the horizon.
  [[nodiscard]] std::vector<double> finalTraces(std::span<const double> u) const;

 private:
  Setup setup_;
  geometry::Vec3 camera_F_;  ///< camera origin in the flange frame
};

/// A straight line in Cartesian space from the tcp toward the pose that puts the camera
/// `standoff_m` above `target_W` (orientation kept), at most `step_m` per step, mapped to joints
/// by IK nearest the previous waypoint and clipped to the step and joint limits. Flattened u.
std::vector<double> straightLineSeed(const robot::RobotModel& robot, const JointVector& q0,
                                     const geometry::Vec3& target_W, int horizon, double standoff_m,
                                     double step_m, const JointVector& max_step_rad);

/// How a solve ended (before classification into a PlanOutcome).
enum class SolveStatus { kConverged, kStopped, kInfeasible, kTimeBudget, kCanceled, kError };

struct SolveOptions {
  int max_iterations = 60;
  double tolerance = 1e-5;
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
  const std::atomic<bool>* cancel = nullptr;
};

struct SolveReport {
  SolveStatus status = SolveStatus::kError;
  std::vector<double> u;  ///< the solution, or the best feasible iterate (empty: none)
  double cost = 0.0;
  bool feasible = false;  ///< u satisfies every bound and constraint
  int iterations = 0;
  std::string solver_status;  ///< Ipopt's return status, for messages
};

/// Solves the problem with Ipopt (interior point, limited-memory BFGS Hessian) from u_start.
/// Returns the solution, or on a stop (time, cancel, iteration limit, failure) the best
/// feasible point evaluated so far.
SolveReport solveHorizon(const HorizonProblem& problem, std::span<const double> u_start,
                         const SolveOptions& options);

/// The planner both plugins are: termination test, seed, warm start, Ipopt solve, outcome.
/// A plugin supplies its parameters, weights, seed target, termination rule and self-test.
class GbspPlanner : public plugin::Planner {
 public:
  Expected<void> configure(const plugin::PlannerContext& context,
                           const std::string& params_yaml) final;
  plugin::PlanResult plan(const plugin::PlanRequest& request) final;

  [[nodiscard]] const GbspParams& params() const { return params_; }

 protected:
  /// The plugin's own keys (the shared ones are read before).
  virtual void readParams(config::MapReader& reader) = 0;
  /// kNone to keep planning, else why to stop (checked before any optimisation).
  virtual plugin::Termination termination(const plugin::PlanRequest& request) const = 0;
  /// β^m for every region at episode time k (= episode_step + t within the horizon).
  virtual std::vector<double> weights(const belief::WorldSnapshot& snapshot, double k) const = 0;
  /// The point the seed heads for (the camera stops standoff above it); none: hold still.
  virtual std::optional<geometry::Vec3> seedTarget(const belief::WorldSnapshot& s) const = 0;

  /// Runs a canned problem: plans on it and checks the plan lowers tr(Σ) of region
  /// `checked_region` along its waypoints (independently, through core/belief) to at most
  /// `max_ratio` of what standing still gives, within limits and with u_T = 0.
  Expected<void> checkCannedPlan(const plugin::PlanRequest& request, int checked_region,
                                 double max_ratio);

  [[nodiscard]] const plugin::PlannerContext& context() const { return context_; }

  GbspParams params_;

 private:
  plugin::PlanResult planLocked(const plugin::PlanRequest& request, bool use_warm_start);

  plugin::PlannerContext context_;
  bool configured_ = false;
  std::mutex mutex_;  ///< plan() and the warm-start state
  // Warm start: the last plan's start, increments and path.
  JointVector last_q0_ = JointVector::Constant(std::numeric_limits<double>::quiet_NaN());
  std::vector<double> last_u_;
  std::vector<JointVector> last_path_;
};

}  // namespace rfgrasp::gbsp
