#include "daemon/task_service.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <nlohmann/json.hpp>

#include "api/codecs.hpp"

namespace rfgrasp::daemon {

using nlohmann::json;

// Relays the engine's progress into the journal and the event stream.
class TaskService::Observer final : public engine::TaskObserver {
 public:
  Observer(TaskService& svc, api::TaskRecord& task) : svc_(svc), task_(task) {}
  void onPhase(engine::Phase phase) override {
    task_.phase = phase;
    {
      std::lock_guard lock(svc_.mutex_);
      task_.cancel_requested = task_.cancel_requested || svc_.cancel_requested_;
    }
    if (auto ok = svc_.journal_.updateTask(task_); !ok) {
      spdlog::error("journal: {}", ok.error().message);
    }
    svc_.publish("task.phase", task_.id, json{{"phase", engine::toString(phase)}}.dump());
  }
  void onEvent(const std::string& type, const std::string& detail_json) override {
    if (type == "grasp_attempt") ++svc_.grasp_attempts_;
    if (type == "grasp_success") ++svc_.grasp_successes_;
    svc_.publish("task." + type, task_.id, detail_json);
  }

 private:
  TaskService& svc_;
  api::TaskRecord& task_;
};

class TaskService::SubscriptionImpl final : public api::Subscription {
 public:
  SubscriptionImpl(TaskService& svc, int id) : svc_(svc), id_(id) {}
  ~SubscriptionImpl() override {
    std::lock_guard lock(svc_.subscribers_mutex_);
    svc_.subscribers_.erase(id_);
  }

 private:
  TaskService& svc_;
  int id_;
};

TaskService::TaskService(Journal& journal, engine::TaskRunner& runner, CellControl& cell,
                         PluginControl& plugins, TaskServiceOptions options)
    : journal_(journal), runner_(runner), cell_(cell), plugins_(plugins),
      options_(std::move(options)) {}

TaskService::~TaskService() { shutdown("daemon stopped"); }

Expected<void> TaskService::start() {
  auto interrupted = journal_.interruptRunningTasks(
      "the daemon stopped while this task was running; POST /v1/tasks/{id}/requeue to run it "
      "again");
  if (!interrupted) return std::unexpected(interrupted.error());
  for (const auto& t : *interrupted) {
    spdlog::warn("task {} was running when the daemon stopped: marked interrupted", t.id);
    publish("task.finished", t.id,
            json{{"state", "interrupted"}, {"reason", t.report.failure_reason}}.dump());
  }
  // The last inventory survives a restart.
  if (auto inv = journal_.tasks(engine::TaskState::kSucceeded, 200)) {
    for (const auto& t : *inv) {
      if (t.spec.kind == engine::TaskKind::kInventory) {
        last_inventory_ = t.report.inventory;
        have_inventory_ = true;
        break;
      }
    }
  }
  std::lock_guard lock(mutex_);
  started_ = true;
  worker_ = std::thread([this] { workerLoop(); });
  return {};
}

void TaskService::shutdown(const std::string& reason) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return;
    stopping_ = true;
    if (!running_id_.empty()) {
      interrupt_reason_ = reason;
      cancel_running_ = true;
    }
  }
  wake_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void TaskService::signalWork() {
  {
    std::lock_guard lock(mutex_);
    work_signal_ = true;
  }
  wake_.notify_all();
}

api::CellMode TaskService::modeLocked() const {
  if (estop_) return api::CellMode::kEmergencyStop;
  if (!fault_.empty()) return api::CellMode::kFault;
  if (!running_id_.empty()) return api::CellMode::kBusy;
  return api::CellMode::kIdle;
}

void TaskService::publish(const std::string& type, const std::string& task_id,
                          const std::string& data_json) {
  api::EventRecord e;
  e.type = type;
  e.task_id = task_id;
  e.data_json = data_json;
  auto stored = journal_.appendEvent(e);
  if (!stored) {
    spdlog::error("journal: {}", stored.error().message);
    return;
  }
  std::vector<std::function<void(const api::EventRecord&)>> targets;
  {
    std::lock_guard lock(subscribers_mutex_);
    for (const auto& [id, fn] : subscribers_) targets.push_back(fn);
  }
  for (const auto& fn : targets) fn(*stored);
}

Expected<api::SubmitResult> TaskService::submit(const engine::TaskSpec& spec,
                                                const std::optional<std::string>& key,
                                                const std::string& fingerprint) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return fail(ErrorCode::kUnavailable, "the daemon is shutting down");
  }
  if (auto ok = engine::validate(spec); !ok) return std::unexpected(ok.error());
  api::TaskRecord t;
  t.spec = spec;
  t.state = engine::TaskState::kQueued;
  t.report.state = t.state;
  t.created_at = api::nowRfc3339();
  t.idempotency_key = key;
  t.request_fingerprint = fingerprint;
  auto inserted = journal_.insertTask(t);
  if (!inserted) return std::unexpected(inserted.error());
  if (!inserted->created) {
    if (inserted->task.request_fingerprint != fingerprint) {
      return fail(ErrorCode::kFailedPrecondition,
                  fmt::format("Idempotency-Key '{}' was already used for task {} with a "
                              "different request; use a new key",
                              *key, inserted->task.id));
    }
    return api::SubmitResult{inserted->task, false};
  }
  ++submitted_;
  publish("task.created", inserted->task.id, api::toJson(inserted->task).dump());
  signalWork();
  return api::SubmitResult{inserted->task, true};
}

Expected<api::TaskRecord> TaskService::task(const std::string& id) {
  auto t = journal_.task(id);
  if (!t) return std::unexpected(t.error());
  if (!*t) return fail(ErrorCode::kNotFound, fmt::format("no task '{}'", id));
  return **t;
}

Expected<std::vector<api::TaskRecord>> TaskService::tasks(std::optional<engine::TaskState> state,
                                                          int limit) {
  return journal_.tasks(state, limit);
}

Expected<api::TaskRecord> TaskService::cancel(const std::string& id) {
  auto t = task(id);
  if (!t) return t;
  std::unique_lock lock(mutex_);
  if (engine::isFinal(t->state)) {
    return fail(ErrorCode::kFailedPrecondition,
                fmt::format("task {} already {}; there is nothing to cancel", id,
                            engine::toString(t->state)));
  }
  if (t->state == engine::TaskState::kQueued && running_id_ != id) {
    t->state = engine::TaskState::kCanceled;
    t->report.state = t->state;
    t->report.failure_reason = "canceled before it started";
    t->cancel_requested = true;
    t->finished_at = api::nowRfc3339();
    lock.unlock();
    if (auto ok = journal_.updateTask(*t); !ok) return std::unexpected(ok.error());
    publish("task.finished", id,
            json{{"state", "canceled"}, {"reason", t->report.failure_reason}}.dump());
    return *t;
  }
  // Running: the engine stops the arm safely and ends the task as canceled. The worker owns
  // the running task's record: read it afresh under the lock (its final write is made under
  // it too), so that this write neither revives a finished task nor is lost by the worker's.
  auto fresh = task(id);
  if (!fresh) return fresh;
  if (engine::isFinal(fresh->state)) {
    return fail(ErrorCode::kFailedPrecondition,
                fmt::format("task {} already {}; there is nothing to cancel", id,
                            engine::toString(fresh->state)));
  }
  cancel_running_ = true;
  cancel_requested_ = true;
  fresh->cancel_requested = true;
  if (auto ok = journal_.updateTask(*fresh); !ok) return std::unexpected(ok.error());
  lock.unlock();
  publish("task.cancel_requested", id, "{}");
  return *fresh;
}

Expected<api::TaskRecord> TaskService::requeue(const std::string& id) {
  auto t = task(id);
  if (!t) return t;
  if (t->state != engine::TaskState::kInterrupted && t->state != engine::TaskState::kFailed &&
      t->state != engine::TaskState::kCanceled) {
    return fail(ErrorCode::kFailedPrecondition,
                fmt::format("task {} is {}; only interrupted, failed or canceled tasks can be "
                            "requeued",
                            id, engine::toString(t->state)));
  }
  auto r = submit(t->spec, std::nullopt, t->request_fingerprint);
  if (!r) return std::unexpected(r.error());
  publish("task.requeued", r->task.id, json{{"from", id}}.dump());
  return r->task;
}

Expected<std::vector<engine::InventoryEntry>> TaskService::tags() {
  {
    std::lock_guard lock(mutex_);
    if (have_inventory_) return last_inventory_;
  }
  return fail(ErrorCode::kNotFound,
              "no inventory yet; POST /v1/tasks {\"kind\": \"inventory\"} to read every tag");
}

Expected<api::CellStatus> TaskService::cell() {
  api::CellStatus s = cell_.status();
  std::lock_guard lock(mutex_);
  s.name = options_.cell_name;
  s.hardware = options_.hardware;
  s.mode = modeLocked();
  s.fault = estop_ ? "emergency stop: " + fault_ : fault_;
  s.running_task = running_id_;
  auto queued = journal_.queuedTasks();
  s.queued_tasks = queued ? static_cast<int>(queued->size()) : 0;
  return s;
}

Expected<api::CellStatus> TaskService::emergencyStop(const std::string& reason) {
  cell_.emergencyStop();  // first: motion stops at once
  {
    std::lock_guard lock(mutex_);
    estop_ = true;
    fault_ = reason;
    if (!running_id_.empty()) cancel_running_ = true;
  }
  spdlog::warn("EMERGENCY STOP: {}", reason);
  publish("cell.estop", "", json{{"reason", reason}}.dump());
  return cell();
}

Expected<api::CellStatus> TaskService::reset() {
  {
    std::lock_guard lock(mutex_);
    if (!running_id_.empty()) {
      return fail(ErrorCode::kFailedPrecondition,
                  fmt::format("task {} is still stopping; reset once it has ended", running_id_));
    }
  }
  if (auto ok = cell_.reset(); !ok) return std::unexpected(ok.error());
  {
    std::lock_guard lock(mutex_);
    estop_ = false;
    fault_.clear();
  }
  publish("cell.reset", "", "{}");
  signalWork();
  return cell();
}

Expected<std::vector<api::PluginStatus>> TaskService::plugins() { return plugins_.status(); }
Expected<std::vector<api::SwapView>> TaskService::swaps() { return journal_.swaps(); }

Expected<api::PluginStatus> TaskService::reloadPlugin(const std::string& slot,
                                                      const std::string& path) {
  auto r = plugins_.reload(slot, path);
  if (!r) {
    publish("plugin.reload_failed", "", json{{"slot", slot}, {"reason", r.error().message}}.dump());
    // A plugin's own failure (its self-test) refuses that build: the request's file is at
    // fault, not the daemon, whatever code the plugin chose (422, as the API says).
    if (r.error().code == ErrorCode::kInternal) {
      return fail(ErrorCode::kInvalidArgument, r.error().message);
    }
    return r;
  }
  publish("plugin.swapped", "",
          json{{"slot", slot}, {"name", r->name}, {"version", r->version}, {"path", r->path}}.dump());
  return r;
}

Expected<std::int64_t> TaskService::lastEventId() { return journal_.lastEventId(); }

Expected<std::vector<api::EventRecord>> TaskService::eventsAfter(std::int64_t after_id) {
  return journal_.eventsAfter(after_id);
}

std::unique_ptr<api::Subscription> TaskService::subscribe(
    std::function<void(const api::EventRecord&)> on_event) {
  std::lock_guard lock(subscribers_mutex_);
  const int id = next_subscriber_++;
  subscribers_[id] = std::move(on_event);
  return std::make_unique<SubscriptionImpl>(*this, id);
}

bool TaskService::live() {
  std::lock_guard lock(mutex_);
  return !stopping_;
}

Expected<void> TaskService::ready() {
  std::lock_guard lock(mutex_);
  if (stopping_) return fail(ErrorCode::kUnavailable, "the daemon is shutting down");
  if (!started_) return fail(ErrorCode::kUnavailable, "the task service has not started");
  if (!plugins_.ready()) {
    return fail(ErrorCode::kUnavailable, "a plugin slot is empty; see GET /v1/plugins");
  }
  return {};
}

std::string TaskService::metrics() {
  std::string out;
  out += "# HELP rfgrasp_tasks_submitted_total Tasks accepted since start.\n";
  out += "# TYPE rfgrasp_tasks_submitted_total counter\n";
  out += fmt::format("rfgrasp_tasks_submitted_total {}\n", submitted_.load());
  std::lock_guard lock(mutex_);
  out += "# HELP rfgrasp_tasks_finished_total Tasks finished since start, by final state.\n";
  out += "# TYPE rfgrasp_tasks_finished_total counter\n";
  for (const char* s : {"succeeded", "failed", "canceled", "interrupted"}) {
    auto it = finished_by_state_.find(s);
    out += fmt::format("rfgrasp_tasks_finished_total{{state=\"{}\"}} {}\n", s,
                       it == finished_by_state_.end() ? 0 : it->second);
  }
  out += "# HELP rfgrasp_grasp_attempts_total Grasps attempted.\n";
  out += "# TYPE rfgrasp_grasp_attempts_total counter\n";
  out += fmt::format("rfgrasp_grasp_attempts_total {}\n", grasp_attempts_.load());
  out += "# HELP rfgrasp_grasp_successes_total Grasps that held the wanted item.\n";
  out += "# TYPE rfgrasp_grasp_successes_total counter\n";
  out += fmt::format("rfgrasp_grasp_successes_total {}\n", grasp_successes_.load());
  out += "# HELP rfgrasp_traveled_meters_total End-effector path length.\n";
  out += "# TYPE rfgrasp_traveled_meters_total counter\n";
  out += fmt::format("rfgrasp_traveled_meters_total {:.4f}\n", traveled_m_total_);
  out += "# HELP rfgrasp_cell_mode Cell mode (0 idle, 1 busy, 2 fault, 3 e-stop).\n";
  out += "# TYPE rfgrasp_cell_mode gauge\n";
  out += fmt::format("rfgrasp_cell_mode {}\n", static_cast<int>(modeLocked()));
  return out;
}

bool TaskService::waitIdle(double timeout_s) {
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(timeout_s * 1000));
  while (std::chrono::steady_clock::now() < deadline) {
    {
      std::lock_guard lock(mutex_);
      auto q = journal_.queuedTasks();
      const bool blocked = estop_ || !fault_.empty();
      if (running_id_.empty() && q && (q->empty() || blocked)) return true;
    }
    std::unique_lock lock(mutex_);
    wake_.wait_for(lock, std::chrono::milliseconds(20));
  }
  return false;
}

void TaskService::workerLoop() {
  while (true) {
    api::TaskRecord next;
    {
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, std::chrono::milliseconds(500),
                     [this] { return stopping_ || work_signal_; });
      work_signal_ = false;
      if (stopping_) return;
      if (estop_ || !fault_.empty()) continue;  // the cell waits for a reset
      auto queued = journal_.queuedTasks();
      if (!queued) {
        spdlog::error("journal: {}", queued.error().message);
        continue;
      }
      if (queued->empty()) continue;
      next = queued->front();
      running_id_ = next.id;
      cancel_running_ = false;
      cancel_requested_ = false;
      interrupt_reason_.clear();
    }
    runTask(std::move(next));
    {
      std::lock_guard lock(mutex_);
      running_id_.clear();
    }
    wake_.notify_all();
  }
}

void TaskService::runTask(api::TaskRecord t) {
  const auto t0 = std::chrono::steady_clock::now();
  t.state = engine::TaskState::kRunning;
  t.phase = engine::Phase::kLocalizing;
  t.started_at = api::nowRfc3339();
  t.report.state = t.state;
  if (auto ok = journal_.updateTask(t); !ok) spdlog::error("journal: {}", ok.error().message);
  publish("task.started", t.id, json{{"kind", engine::toString(t.spec.kind)}}.dump());
  spdlog::info("task {} ({}) started", t.id, engine::toString(t.spec.kind));

  Observer observer(*this, t);
  engine::TaskReport report = runner_.run(t.spec, observer, cancel_running_);

  {
    std::lock_guard lock(mutex_);
    if (!interrupt_reason_.empty()) {
      report.state = engine::TaskState::kInterrupted;
      report.failure_reason = interrupt_reason_;
    } else if (estop_ && report.state != engine::TaskState::kSucceeded) {
      report.state = engine::TaskState::kFailed;
      report.failure_reason = "emergency stop: " + fault_;
    }
    if (!report.cell_fault.empty() && !estop_) fault_ = report.cell_fault;
    if (t.spec.kind == engine::TaskKind::kInventory &&
        report.state == engine::TaskState::kSucceeded) {
      last_inventory_ = report.inventory;
      have_inventory_ = true;
    }
    finished_by_state_[engine::toString(report.state)]++;
    traveled_m_total_ += report.traveled_m;
  }
  t.report = report;
  t.state = report.state;
  t.phase = engine::Phase::kDone;
  t.finished_at = api::nowRfc3339();
  {
    std::lock_guard lock(mutex_);  // see cancel()
    t.cancel_requested = t.cancel_requested || cancel_requested_;
    if (auto ok = journal_.updateTask(t); !ok) spdlog::error("journal: {}", ok.error().message);
    // The cell is free as soon as the record says the task ended (GET /v1/cell agrees).
    running_id_.clear();
  }
  if (!report.cell_fault.empty()) {
    spdlog::error("cell fault: {}", report.cell_fault);
    publish("cell.fault", t.id, json{{"reason", report.cell_fault}}.dump());
  }
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  publish("task.finished", t.id,
          json{{"state", engine::toString(t.state)},
               {"reason", report.failure_reason},
               {"traveled_m", report.traveled_m},
               {"grasp_attempts", report.grasp_attempts},
               {"wall_s", dt}}
              .dump());
  spdlog::info("task {} {} after {:.1f} s{}", t.id, engine::toString(t.state), dt,
               report.failure_reason.empty() ? "" : ": " + report.failure_reason);
}

}  // namespace rfgrasp::daemon
