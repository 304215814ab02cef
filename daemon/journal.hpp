#pragma once
// The daemon's journal: tasks, their states and events, idempotency keys and plugin swaps in
// SQLite (WAL, synchronous=FULL), so that nothing acknowledged is lost on a crash or restart.
// Thread-safe (one connection, serialised).

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "api/model.hpp"
#include "core/common/error.hpp"

struct sqlite3;

namespace rfgrasp::daemon {

class Journal {
 public:
  /// Opens (creating if needed) the journal database at `path`.
  static Expected<std::unique_ptr<Journal>> open(const std::string& path);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  /// Inserts a new task and assigns its id and sequence number. When the task carries an
  /// idempotency key already used, nothing is inserted and the existing task is returned with
  /// `created = false` (the caller compares fingerprints).
  struct InsertResult {
    api::TaskRecord task;
    bool created = true;
  };
  /// A task that requeues another (`requeued_from` set) is inserted once: a second requeue of
  /// the same task returns the first one's, as a reused key does. With `max_queued` > 0, a new
  /// task is refused (kResourceExhausted) while that many are queued.
  Expected<InsertResult> insertTask(api::TaskRecord task, int max_queued = 0);
  Expected<void> updateTask(const api::TaskRecord& task);
  Expected<std::optional<api::TaskRecord>> task(const std::string& id);
  /// Tasks, newest first; `state` filters when set.
  Expected<std::vector<api::TaskRecord>> tasks(std::optional<engine::TaskState> state,
                                               int limit = 100);
  /// Queued tasks in run order: priority descending, then sequence ascending.
  Expected<std::vector<api::TaskRecord>> queuedTasks();

  /// Appends an event; returns it with its id.
  Expected<api::EventRecord> appendEvent(api::EventRecord event);
  /// Events with id > after_id, oldest first.
  Expected<std::vector<api::EventRecord>> eventsAfter(std::int64_t after_id, int limit = 1000);
  Expected<std::int64_t> lastEventId();
  /// The oldest event kept (0 when none).
  Expected<std::int64_t> firstEventId();

  /// The e-stop latch: set the moment an e-stop is accepted, cleared by a reset; a daemon that
  /// starts with it set comes up stopped.
  Expected<void> setEstopLatch(const std::string& reason, const std::string& at);
  Expected<void> clearEstopLatch();
  /// The latched e-stop's reason, or empty when none is latched.
  Expected<std::optional<std::string>> estopLatch();

  /// What pruning removed.
  struct Pruned {
    long events = 0;
    long keys = 0;
  };
  /// Removes the events older than `events_before` (RFC 3339) except those of queued and
  /// running tasks, the oldest events past the newest `max_events`, and the idempotency keys of
  /// tasks created before `keys_before` (the tasks stay).
  Expected<Pruned> prune(const std::string& events_before, int max_events,
                         const std::string& keys_before);

  /// At start-up: every task still marked running is set to interrupted (its report says so).
  Expected<std::vector<api::TaskRecord>> interruptRunningTasks(const std::string& reason);

  Expected<void> recordSwap(const api::SwapView& swap);
  Expected<std::vector<api::SwapView>> swaps(int limit = 100);

 private:
  explicit Journal(sqlite3* db) : db_(db) {}
  Expected<void> exec(const std::string& sql);
  std::mutex mutex_;
  sqlite3* db_ = nullptr;
};

}  // namespace rfgrasp::daemon
