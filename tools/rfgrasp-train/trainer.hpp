#pragma once
// Training of the DQN grasping policies in the simulated cell (paper §V-B "Training Details"):
// seeded scenes from the generator (seeds below 9000; 9000 and up are for evaluation), Huber
// loss on the executed pixel only, SGD (lr 1e-4, momentum 0.9, weight decay 2e-5), discount 0.2
// with the next state's max Q as future value, epsilon-greedy exploration and rank-based
// prioritized replay.
//
// Replay (the paper's rule, made explicit): after each executed grasp, one stored experience is
// replayed. Candidates are the experiences with reward >= rho_i = 0.05 + min(0.05 i, 4) when
// there are any; since rho_i exceeds the largest reward (1) from iteration 20 on, the candidates
// are then all experiences. Among the candidates, ranked by surprise |Q - y| (largest first),
// rank k is drawn with a power law: k = floor(u^alpha * n) with u uniform in [0, 1) and
// alpha = replay_power (VPG's numpy.random.power(2) on the ascending order, mirrored).

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/robot/robot_model.hpp"
#include "plugins/dqn_core/dqn_policy.hpp"
#include "sim/grasp_cell/sim_grasp_cell.hpp"

namespace rfgrasp::train {

// The simulated grasping cell the trainer, the evaluation and the bench share (sim/grasp_cell).
using sim::GraspCellOptions;
using sim::GraspOutcome;
using sim::graspReward;
using sim::SimGraspCell;

struct TrainerConfig {
  std::uint64_t seed = 1;
  int iterations = 500;
  dqn::AttentionKind attention = dqn::AttentionKind::kRf;
  dqn::PolicyParams policy;
  dqn::TrainOptions sgd;
  double discount = 0.2;
  double epsilon_start = 0.5;
  double epsilon_end = 0.1;
  double epsilon_decay = 0.995;  ///< per iteration
  double replay_power = 2.0;
  int max_attempts = 5;      ///< grasps per scene before a new scene
  double rf_sigma_m = 0.01;  ///< simulated RF localization error (per axis, x and y)
  int min_occluders = 0, max_occluders = 1;
  int min_objects = 3, max_objects = 8;
  /// Curriculum: the first curriculum_iterations iterations draw easy scenes (no occluders,
  /// easy_min_objects..easy_max_objects objects); 0 disables it.
  int curriculum_iterations = 0;
  int easy_min_objects = 1, easy_max_objects = 4;
  /// Replayed experiences trained with each executed grasp (in the same step).
  int replay_batch = 1;
  std::uint64_t max_scene_seed = 9000;  ///< scene seeds are drawn in [0, max_scene_seed)
  int success_window = 50;
  int checkpoint_every = 25;
  std::string checkpoint_dir;  ///< empty: no checkpoints
  std::string init_weights;    ///< start from these weights instead of a fresh network
  GraspCellOptions cell;
  /// Scene source for tests: when set, used instead of the generator.
  std::function<Expected<sim::Scene>(std::uint64_t seed)> scene_factory;
};

/// One row of the learning curve.
struct CurveRow {
  int iteration = 0;
  int episode = 0;
  double loss = 0.0;         ///< Huber loss of the executed sample before its step
  double replay_loss = 0.0;  ///< of the replayed sample (0 when none)
  double reward = 0.0;
  bool target = false;
  bool any_grasp = false;
  double success_rate = 0.0;  ///< grasps of anything, running over success_window
  double target_rate = 0.0;   ///< grasps of the target, running over success_window
  double epsilon = 0.0;
  double q = 0.0;
  double seconds = 0.0;
};

/// rho_i of the paper.
double replayThreshold(int iteration);

class Trainer {
 public:
  static Expected<std::unique_ptr<Trainer>> create(const TrainerConfig& config,
                                                   std::shared_ptr<const robot::RobotModel> robot);
  ~Trainer();

  /// Continues from checkpoint_dir when it holds a checkpoint (returns true), else false.
  Expected<bool> resume();
  /// Runs until `config.iterations` iterations are done; `progress` sees each row.
  Expected<void> run(const std::function<void(const CurveRow&)>& progress);
  Expected<CurveRow> step();
  Expected<void> saveCheckpoint() const;

  [[nodiscard]] int iteration() const { return iteration_; }
  [[nodiscard]] const std::vector<CurveRow>& curve() const { return curve_; }
  [[nodiscard]] dqn::QNetwork& network() { return *net_; }
  /// Mean Huber loss of the network over every stored experience (for tests and reports).
  Expected<double> replayLoss() const;
  /// Trains on replayed experiences only (no new grasps), n steps.
  Expected<void> replayOnly(int steps);

 private:
  struct Experience;
  struct Current;
  Trainer() = default;
  Expected<void> newEpisode();
  Expected<void> observeCurrent();
  Expected<dqn::PreparedState> prepare(const vision::Heightmaps& crop_source,
                                       const dqn::Focus& focus) const;
  std::optional<std::size_t> pickReplay(std::size_t exclude);
  dqn::QInput inputOf(const Experience& e) const;

  TrainerConfig config_;
  std::shared_ptr<const robot::RobotModel> robot_;
  std::optional<dqn::QNetwork> net_;
  std::mt19937_64 rng_;
  int iteration_ = 0;
  int episode_ = 0;
  std::vector<CurveRow> curve_;
  std::vector<Experience> replay_;
  std::unique_ptr<Current> current_;
  std::deque<int> recent_any_, recent_target_;
};

/// Writes the curve as CSV (one header line, one row per iteration).
Expected<void> writeCurveCsv(const std::vector<CurveRow>& curve, const std::string& path);
/// Draws the running success rates and the (smoothed) loss against iterations as a PNG.
Expected<void> writeCurvePng(const std::vector<CurveRow>& curve, const std::string& path);

}  // namespace rfgrasp::train
