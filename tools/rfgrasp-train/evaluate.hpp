#pragma once
// Greedy evaluation of grasp policies on held-out scene seeds (9000 and up by convention):
// episodes of at most max_attempts attempts in the simulated grasping cell, ended by grasping
// the target. As in the engine, a refusal of the policy (no grasp it can execute safely) is an
// attempt that executes nothing, and the next decision is made from a view beside the target.
// The policy is any plugin::GraspPolicy: a loaded plugin (rfgrasp-bench grasp) or the weights
// in an in-process DqnGraspPolicy (rfgrasp-train --evaluate).

#include <functional>
#include <string>

#include "tools/rfgrasp-train/trainer.hpp"

namespace rfgrasp::train {

struct EvalConfig {
  std::string weights;
  bool untrained = false;  ///< a fresh network (seeded by trainer.seed) instead of weights
  /// A diagnostic, not a policy: grasp the target from the simulator's ground truth (its
  /// centre, fingers across its narrowest side). Measures what the simulated grasp itself allows.
  bool oracle = false;
  int episodes = 20;
  std::uint64_t first_seed = 9000;
  int max_attempts = 10;
  TrainerConfig trainer;  ///< attention, policy, scene and cell settings
};

struct EvalResult {
  int episodes = 0, targets = 0, grasps = 0, successful_grasps = 0;
  int refusals = 0;                  ///< decisions the policy refused (attempts, not grasps)
  double grasp_efficiency = 0.0;     ///< grasps that lifted something / all grasps
  double target_success_rate = 0.0;  ///< episodes whose target was picked
  double attempts_mean = 0.0;        ///< grasps and refusals per episode
  double inference_ms_median = 0.0;  ///< one decide() (16 rotations and the checks)
};

/// Episodes with `policy` deciding each grasp. Each request carries both the tag's location
/// (with trainer.rf_sigma_m of noise) and the target's colour: RF and colour policies each use
/// theirs.
Expected<EvalResult> evaluatePolicy(const EvalConfig& config,
                                    std::shared_ptr<const robot::RobotModel> robot,
                                    plugin::GraspPolicy& policy,
                                    const std::function<void(const std::string&)>& log);

/// rfgrasp-train --evaluate: config.weights (or a fresh network) in an in-process
/// DqnGraspPolicy with the trainer's policy parameters.
Expected<EvalResult> evaluate(const EvalConfig& config,
                              std::shared_ptr<const robot::RobotModel> robot,
                              const std::function<void(const std::string&)>& log);

}  // namespace rfgrasp::train
