#pragma once
// A Service that keeps tasks in memory and never fails on its own: enough to check routing,
// codes and auth (the router's tests) and to run the router under a fuzzer, where any 500 is
// then a bug of the router's.

#include <string>
#include <vector>

#include "api/service.hpp"

namespace rfgrasp::api::testing {

class MemoryService final : public Service {
 public:
  Expected<SubmitResult> submit(const engine::TaskSpec& spec, const std::optional<std::string>& key,
                                const std::string& fp) override {
    for (const auto& t : tasks_) {
      if (key && t.idempotency_key == key) {
        if (t.request_fingerprint != fp) return fail(ErrorCode::kFailedPrecondition, "key reused");
        return SubmitResult{t, false};
      }
    }
    TaskRecord t;
    t.id = "t-" + std::to_string(tasks_.size() + 1);
    t.spec = spec;
    t.idempotency_key = key;
    t.request_fingerprint = fp;
    tasks_.push_back(t);
    return SubmitResult{t, true};
  }
  Expected<TaskRecord> task(const std::string& id) override {
    for (const auto& t : tasks_)
      if (t.id == id) return t;
    return fail(ErrorCode::kNotFound, "no task '" + id + "'");
  }
  Expected<std::vector<TaskRecord>> tasks(std::optional<engine::TaskState>, int) override {
    return tasks_;
  }
  Expected<TaskRecord> cancel(const std::string& id) override {
    auto t = task(id);
    if (!t) return t;
    return fail(ErrorCode::kFailedPrecondition, "task " + id + " already succeeded");
  }
  Expected<SubmitResult> requeue(const std::string& id) override {
    auto t = task(id);
    if (!t) return std::unexpected(t.error());
    return SubmitResult{*t, true};
  }
  Expected<std::vector<engine::InventoryEntry>> tags() override {
    return std::vector<engine::InventoryEntry>{};
  }
  Expected<CellStatus> cell() override { return CellStatus{}; }
  Expected<Capabilities> capabilities() override {
    Capabilities c;
    c.task_kinds = {"retrieve", "sort", "inventory"};
    c.bins = {{"bin-a", {0.35, 0.45, 0.3}}};
    c.default_bin = "bin-a";
    return c;
  }
  Expected<CellStatus> emergencyStop(const std::string& reason) override {
    last_estop = reason;
    return CellStatus{};
  }
  Expected<CellStatus> reset() override { return CellStatus{}; }
  Expected<std::vector<PluginStatus>> plugins() override { return std::vector<PluginStatus>{}; }
  Expected<std::vector<SwapView>> swaps() override { return std::vector<SwapView>{}; }
  Expected<PluginStatus> reloadPlugin(const std::string& slot, const std::string&) override {
    return PluginStatus{slot, "x", "1.0.0", "", "", true, ""};
  }
  Expected<std::int64_t> lastEventId() override { return 0; }
  Expected<std::vector<EventRecord>> eventsAfter(std::int64_t, int) override {
    return std::vector<EventRecord>{};
  }
  Expected<std::int64_t> firstEventId() override { return 0; }
  std::unique_ptr<Subscription> subscribe(std::function<void(const EventRecord&)>) override {
    return nullptr;
  }
  bool live() override { return true; }
  Expected<void> ready() override { return {}; }
  std::string metrics() override { return "rfgrasp_up 1\n"; }
  std::vector<TaskRecord> tasks_;
  std::string last_estop;
};

}  // namespace rfgrasp::api::testing
