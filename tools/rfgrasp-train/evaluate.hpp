#pragma once
// Greedy evaluation of trained weights on held-out scene seeds (9000 and up by convention):
// episodes of at most max_attempts grasps, ended by grasping the target.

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
  TrainerConfig trainer;   ///< attention, policy, scene and cell settings
};

struct EvalResult {
  int episodes = 0, targets = 0, grasps = 0, successful_grasps = 0;
  double grasp_efficiency = 0.0;     ///< grasps that lifted something / all grasps
  double target_success_rate = 0.0;  ///< episodes whose target was picked
  double attempts_mean = 0.0;
  double inference_ms_median = 0.0;  ///< one predict over all rotations
};

Expected<EvalResult> evaluate(const EvalConfig& config,
                              std::shared_ptr<const robot::RobotModel> robot,
                              const std::function<void(const std::string&)>& log);

}  // namespace rfgrasp::train
