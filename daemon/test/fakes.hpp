#pragma once
// Test doubles for the task service: a runner that follows a script, a cell and plugin slots.

#include <condition_variable>
#include <mutex>
#include <stdexcept>

#include "daemon/task_service.hpp"

namespace rfgrasp::daemon::testing {

/// Runs tasks by script: each run waits until released (or canceled), then reports `next`.
class ScriptedRunner final : public engine::TaskRunner {
 public:
  engine::TaskReport run(const engine::TaskSpec& spec, engine::TaskObserver& observer,
                         const std::atomic<bool>& cancel) override {
    observer.onPhase(engine::Phase::kExploring);
    observer.onEvent(engine::events::GraspAttempt{.attempt = 1});
    std::unique_lock lock(mutex_);
    ++started_;
    started_cv_.notify_all();
    // The engine's contract is to poll its cancel flag; so does this fake.
    while (!cv_.wait_for(lock, std::chrono::milliseconds(5),
                         [&] { return released_ > 0 || cancel.load() || !hold_; })) {
    }
    if (released_ > 0) --released_;
    runs_.push_back(spec);
    if (throw_next) {
      throw_next = false;
      throw std::runtime_error("scripted engine failure");
    }
    engine::TaskReport r = next;
    if (cancel.load()) {
      r.state = engine::TaskState::kCanceled;
      r.failure_reason = "canceled by request";
    }
    return r;
  }
  void release() {
    std::lock_guard lock(mutex_);
    ++released_;
    cv_.notify_all();
  }
  void setHold(bool hold) {
    std::lock_guard lock(mutex_);
    hold_ = hold;
    cv_.notify_all();
  }
  bool waitStarted(int n, double timeout_s = 5.0) {
    std::unique_lock lock(mutex_);
    return started_cv_.wait_for(lock, std::chrono::milliseconds(static_cast<int>(timeout_s * 1000)),
                                [&] { return started_ >= n; });
  }
  std::vector<engine::TaskSpec> runs() {
    std::lock_guard lock(mutex_);
    return runs_;
  }
  /// The next run throws (as a bug in the engine or a plugin would) instead of reporting.
  bool throw_next = false;
  engine::TaskReport next = [] {
    engine::TaskReport r;
    r.state = engine::TaskState::kSucceeded;
    r.traveled_m = 1.25;
    r.grasp_attempts = 1;
    r.grasp_successes = 1;
    return r;
  }();

 private:
  std::mutex mutex_;
  std::condition_variable cv_, started_cv_;
  int released_ = 0;
  int started_ = 0;
  bool hold_ = true;
  std::vector<engine::TaskSpec> runs_;
};

class FakeCell final : public CellControl {
 public:
  api::CellStatus status() override {
    api::CellStatus s;
    s.q_rad = {0, 0, 0, 0, 0, 0};
    return s;
  }
  void emergencyStop() override { ++estops; }
  Expected<void> reset() override {
    if (latched) return fail(ErrorCode::kFailedPrecondition, "e-stop button still pressed");
    return {};
  }
  Expected<void> ready() override {
    if (!not_ready.empty()) return fail(ErrorCode::kUnavailable, not_ready);
    return {};
  }
  int estops = 0;
  bool latched = false;
  std::string not_ready;  ///< set: ready() fails with it
};

class FakePlugins final : public PluginControl {
 public:
  std::vector<api::PluginStatus> status() override {
    return {{"planner", "p", "1.0.0", "", "", true, ""}};
  }
  Expected<api::PluginStatus> reload(const std::string& slot, const std::string& path) override {
    if (slot != "planner") return fail(ErrorCode::kNotFound, "no plugin slot '" + slot + "'");
    if (path == "bad_selftest.so") {
      return fail(ErrorCode::kInternal, "planner reload failed at self_test: wrong answer");
    }
    return api::PluginStatus{"planner", "p", "2.0.0", "", "", true, ""};
  }
  [[nodiscard]] bool ready() const override { return true; }
};

}  // namespace rfgrasp::daemon::testing
