#pragma once
// The engine in-process on the simulated cell: a scenario of configs/scenarios, the cell's
// robot, RF calibrated from reference tags as at installation, scripted plugins handed to the
// engine directly (no loader), and a fake clock. Each test runs one task and reads its report,
// its phases and its events.

#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/engine/mechanical_search.hpp"
#include "sim/drivers/sim_cell.hpp"

namespace rfgrasp::engine::testing {

/// sort-open-table.yaml (the scene of most tests): block_a's tag (the target), its blue can's,
/// and where the can stands (its top 10 cm above the table).
inline constexpr const char* kSceneFile = "sort-open-table.yaml";
inline constexpr const char* kTargetEpc = "3034257BF7194E4000000065";
inline constexpr const char* kCanEpc = "3034257BF7195A0000000067";
inline constexpr double kCanX_m = 0.84, kCanY_m = 0.17;

/// What the engine reported, in order.
class RecordingObserver final : public TaskObserver {
 public:
  void onPhase(Phase phase) override;
  void onEvent(const Event& event) override;

  std::vector<Phase> phases;
  std::vector<Event> events;
  /// Called after each phase is recorded (a test cancels from here).
  std::function<void(Phase)> on_phase;

  /// The events of type T, in order.
  template <typename T>
  std::vector<T> all() const {
    std::vector<T> out;
    for (const auto& e : events) {
      if (const T* t = std::get_if<T>(&e)) out.push_back(*t);
    }
    return out;
  }
  /// The event types in order ("tag_located", "planner_step", ...).
  std::vector<std::string> types() const;
};

/// A clock that moves one second per reading: phase times are exact.
struct FakeClock {
  double now_s = 100.0;
  Clock clock() {
    return [this] { return now_s += 1.0; };
  }
};

class EngineTest : public ::testing::Test {
 protected:
  /// Builds the cell on `scenario` (a file name in configs/scenarios) with these plugins.
  void build(const std::string& scenario, std::shared_ptr<plugin::Planner> planner,
             std::shared_ptr<plugin::GraspPolicy> policy);
  /// Runs one task to its end.
  TaskReport run(const TaskSpec& spec);
  static TaskSpec retrieve(const std::string& epc = kTargetEpc, int max_attempts = 3);

  std::shared_ptr<const robot::RobotModel> robot_;
  std::unique_ptr<sim::SimCell> sim_;
  std::unique_ptr<MechanicalSearch> engine_;
  RecordingObserver observer_;
  std::atomic<bool> cancel_{false};
  FakeClock clock_;
  /// Between the engine and the simulated reader: a test may rewrite what it reads.
  std::function<void(std::vector<hw::TagRead>&)> rewrite_reads;
  /// Set before build(): changes the engine's settings from the cell's.
  std::function<void(EngineConfig&)> configure;

 private:
  class Reader;
  /// The engine's settings for the built cell: its config's, with its scene's bins.
  EngineConfig engineConfigOfCell() const;
  std::unique_ptr<hw::RfReader> reader_;
  config::CellConfig config_;
};

}  // namespace rfgrasp::engine::testing
