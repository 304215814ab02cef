#pragma once
// What the HTTP layer serves: the daemon implements this, the API maps it onto routes. Plain
// types in, Expected out; no transport here.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "api/model.hpp"
#include "core/common/error.hpp"

namespace rfgrasp::api {

struct SubmitResult {
  TaskRecord task;
  bool created = true;  ///< false: an earlier request with the same idempotency key
};

/// A live subscription to the event stream; destroying it unsubscribes.
class Subscription {
 public:
  virtual ~Subscription() = default;
};

class Service {
 public:
  virtual ~Service() = default;

  /// Queues a task. With an idempotency key already used for the same request, returns that
  /// task (created = false); for a different request, kFailedPrecondition.
  virtual Expected<SubmitResult> submit(const engine::TaskSpec& spec,
                                        const std::optional<std::string>& idempotency_key,
                                        const std::string& request_fingerprint) = 0;
  virtual Expected<TaskRecord> task(const std::string& id) = 0;
  virtual Expected<std::vector<TaskRecord>> tasks(std::optional<engine::TaskState> state,
                                                  int limit) = 0;
  /// Cancels a queued or running task; kFailedPrecondition (naming its state) when finished.
  virtual Expected<TaskRecord> cancel(const std::string& id) = 0;
  /// Queues an interrupted, failed or canceled task again, as a new task that refers to it.
  /// Idempotent: a second requeue of the same task answers the first one's (created = false).
  virtual Expected<SubmitResult> requeue(const std::string& id) = 0;

  virtual Expected<std::vector<engine::InventoryEntry>> tags() = 0;
  virtual Expected<CellStatus> cell() = 0;
  virtual Expected<CellStatus> emergencyStop(const std::string& reason) = 0;
  virtual Expected<CellStatus> reset() = 0;

  virtual Expected<std::vector<PluginStatus>> plugins() = 0;
  virtual Expected<std::vector<SwapView>> swaps() = 0;
  /// Reloads a slot ("planner" or "grasp_policy") from `path` (empty: the configured file).
  virtual Expected<PluginStatus> reloadPlugin(const std::string& slot, const std::string& path) = 0;

  /// The newest event's id (0 when none).
  virtual Expected<std::int64_t> lastEventId() = 0;
  /// At most `limit` events after `after_id` (for Last-Event-ID resume), oldest first; a
  /// reader pages on from the last one's id until a page comes back short.
  virtual Expected<std::vector<EventRecord>> eventsAfter(std::int64_t after_id,
                                                         int limit = 1000) = 0;
  /// The oldest event still kept (0 when none): older ones were pruned.
  virtual Expected<std::int64_t> firstEventId() = 0;
  /// Calls `on_event` (from the daemon's threads) for every event appended from now on.
  virtual std::unique_ptr<Subscription> subscribe(
      std::function<void(const EventRecord&)> on_event) = 0;

  /// What the cell offers: task kinds, bins, classes, workspace, limits, plugin versions.
  virtual Expected<Capabilities> capabilities() = 0;
  /// Liveness and readiness (ready: the cell is up and plugins are loaded), with a reason.
  virtual bool live() = 0;
  virtual Expected<void> ready() = 0;
  /// Prometheus text exposition of the daemon's counters.
  virtual std::string metrics() = 0;
};

}  // namespace rfgrasp::api
