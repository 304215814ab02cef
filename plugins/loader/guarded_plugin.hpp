#pragma once
// A plugin's calls with a time budget and a catch: the host hands the engine these wrappers,
// never the plugin itself, so a plugin that throws or hangs fails the call that met it (the
// engine fails the task with the reason and the arm stays where it stopped) instead of taking
// the daemon with it.
//
// Each call runs on a thread of its own over copies of what the request points to, so a call
// abandoned at its budget can go on (or never return) without touching the engine's memory;
// it keeps its instance, and so the plugin's library, alive. A call that overran marks the
// slot unhealthy: every later call fails at once until a reload puts a fresh instance in.

#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "plugins/sdk/grasp_policy.hpp"
#include "plugins/sdk/planner.hpp"

namespace rfgrasp::plugin {

/// A slot's health, shared by the host and the wrappers it hands out.
class SlotHealth {
 public:
  explicit SlotHealth(std::string slot) : slot_(std::move(slot)) {}
  void markUnhealthy(const std::string& why);
  void clear();
  /// Why the slot is unhealthy, or empty when it is healthy.
  [[nodiscard]] std::optional<std::string> problem() const;
  [[nodiscard]] const std::string& slot() const { return slot_; }

 private:
  std::string slot_;
  mutable std::mutex mutex_;
  std::optional<std::string> problem_;
};

class GuardedPlanner final : public Planner {
 public:
  GuardedPlanner(std::shared_ptr<Planner> inner, double budget_s,
                 std::shared_ptr<SlotHealth> health)
      : inner_(std::move(inner)), budget_s_(budget_s), health_(std::move(health)) {}
  Expected<void> configure(const PlannerContext& context, const std::string& params_yaml) override;
  /// A call that throws, overruns or meets an unhealthy slot returns PlanOutcome::kFailed.
  PlanResult plan(const PlanRequest& request) override;
  Expected<void> selfTest() override;

 private:
  std::shared_ptr<Planner> inner_;
  double budget_s_;
  std::shared_ptr<SlotHealth> health_;
};

class GuardedGraspPolicy final : public GraspPolicy {
 public:
  GuardedGraspPolicy(std::shared_ptr<GraspPolicy> inner, double budget_s,
                     std::shared_ptr<SlotHealth> health)
      : inner_(std::move(inner)), budget_s_(budget_s), health_(std::move(health)) {}
  Expected<void> configure(const GraspContext& context, const std::string& params_yaml) override;
  /// A call that throws, overruns or meets an unhealthy slot is kUnavailable, saying which.
  Expected<GraspDecision> decide(const GraspRequest& request) override;
  Expected<void> selfTest() override;

 private:
  std::shared_ptr<GraspPolicy> inner_;
  double budget_s_;
  std::shared_ptr<SlotHealth> health_;
};

}  // namespace rfgrasp::plugin
