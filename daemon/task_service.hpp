#pragma once
// The daemon's task service: a priority queue of tasks journaled in SQLite, one task running on
// the arm at a time (a worker thread), cancel / requeue, e-stop and reset, the event stream, and
// the plugin slots. It implements api::Service; the HTTP layer maps routes onto it.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <thread>

#include "api/service.hpp"
#include "core/config/cell_config.hpp"
#include "core/engine/task.hpp"
#include "daemon/journal.hpp"
#include "daemon/metrics.hpp"

namespace rfgrasp::daemon {

/// What the service needs of the cell besides running tasks.
class CellControl {
 public:
  virtual ~CellControl() = default;
  /// Joint state and gripper (the mode and task fields are filled by the service).
  virtual api::CellStatus status() = 0;
  /// Halts all motion at once.
  virtual void emergencyStop() = 0;
  /// Clears device faults; fails when a cause persists.
  virtual Expected<void> reset() = 0;
  /// Whether every device can serve a task now; else kUnavailable naming the one that cannot.
  virtual Expected<void> ready() = 0;
};

/// The plugin slots as the service sees them.
class PluginControl {
 public:
  virtual ~PluginControl() = default;
  virtual std::vector<api::PluginStatus> status() = 0;
  virtual Expected<api::PluginStatus> reload(const std::string& slot, const std::string& path) = 0;
  [[nodiscard]] virtual bool ready() const = 0;
};

struct TaskServiceOptions {
  std::string cell_name = "cell";
  std::string hardware = "sim";
  /// Past it, submit() is kResourceExhausted (429).
  int max_queued_tasks = config::ApiLimits{}.max_queued_tasks;
  config::RetentionConfig retention;  ///< what prune() keeps, and how often the worker prunes
  /// What GET /v1/capabilities answers (its plugins are filled per request).
  api::Capabilities capabilities;
};

class TaskService final : public api::Service {
 public:
  TaskService(Journal& journal, engine::TaskRunner& runner, CellControl& cell,
              PluginControl& plugins, TaskServiceOptions options);
  ~TaskService() override;

  /// Recovers from the journal (tasks left running become interrupted) and starts the worker.
  Expected<void> start();
  /// Stops taking tasks; the running task stops the arm safely and is marked interrupted.
  void shutdown(const std::string& reason);

  // api::Service
  Expected<api::SubmitResult> submit(const engine::TaskSpec& spec,
                                     const std::optional<std::string>& idempotency_key,
                                     const std::string& request_fingerprint) override;
  Expected<api::TaskRecord> task(const std::string& id) override;
  Expected<std::vector<api::TaskRecord>> tasks(std::optional<engine::TaskState> state,
                                               int limit) override;
  Expected<api::TaskRecord> cancel(const std::string& id) override;
  Expected<api::SubmitResult> requeue(const std::string& id) override;
  Expected<std::vector<engine::InventoryEntry>> tags() override;
  Expected<api::CellStatus> cell() override;
  Expected<api::CellStatus> emergencyStop(const std::string& reason) override;
  Expected<api::CellStatus> reset() override;
  Expected<std::vector<api::PluginStatus>> plugins() override;
  Expected<api::Capabilities> capabilities() override;
  Expected<std::vector<api::SwapView>> swaps() override;
  Expected<api::PluginStatus> reloadPlugin(const std::string& slot,
                                           const std::string& path) override;
  Expected<std::int64_t> lastEventId() override;
  Expected<std::vector<api::EventRecord>> eventsAfter(std::int64_t after_id,
                                                      int limit = 1000) override;
  Expected<std::int64_t> firstEventId() override;
  std::unique_ptr<api::Subscription> subscribe(
      std::function<void(const api::EventRecord&)> on_event) override;
  bool live() override;
  Expected<void> ready() override;
  std::string metrics() override;

  /// Blocks until no task is queued or running (tests and drains), or the timeout passes.
  bool waitIdle(double timeout_s);

  /// Appends an event to the journal and delivers it to subscribers, in id order.
  void publish(const std::string& type, const std::string& task_id, const std::string& data_json);

  /// Prunes the journal by the retention options now (the worker also does every period).
  void prune();

 private:
  class Observer;
  class SubscriptionImpl;
  void workerLoop();
  void runTask(api::TaskRecord task);
  engine::TaskReport runGuarded(const api::TaskRecord& task, engine::TaskObserver& observer);
  /// Journals a new queued task (a submit, or a requeue of `requeued_from`), or answers the
  /// one an earlier equal request made.
  Expected<api::SubmitResult> enqueue(const engine::TaskSpec& spec,
                                      const std::optional<std::string>& key,
                                      const std::string& fingerprint,
                                      const std::string& requeued_from);
  api::CellMode modeLocked() const;
  void signalWork();

  Journal& journal_;
  engine::TaskRunner& runner_;
  CellControl& cell_;
  PluginControl& plugins_;
  TaskServiceOptions options_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::thread worker_;
  bool stopping_ = false;
  bool started_ = false;
  bool work_signal_ = false;  ///< something changed that may let a queued task run
  std::string running_id_;
  std::atomic<bool> cancel_running_{false};
  bool cancel_requested_ =
      false;  ///< the running task was canceled over the API (its record says so)
  std::string interrupt_reason_;  ///< set on shutdown: the running task ends interrupted
  std::string fault_;             ///< non-empty: cell in fault until reset
  bool estop_ = false;
  std::vector<engine::InventoryEntry> last_inventory_;
  bool have_inventory_ = false;

  std::mutex publish_mutex_;  ///< journal append and delivery, so streams see ids in order
  std::chrono::steady_clock::time_point last_prune_{};
  std::mutex subscribers_mutex_;
  std::map<int, std::function<void(const api::EventRecord&)>> subscribers_;
  int next_subscriber_ = 0;

  // Counters for /metrics.
  Metrics metrics_;
};

}  // namespace rfgrasp::daemon
