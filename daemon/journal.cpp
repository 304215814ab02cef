#include "daemon/journal.hpp"

#include <fmt/format.h>
#include <sqlite3.h>

#include <nlohmann/json.hpp>

#include "api/codecs.hpp"

namespace rfgrasp::daemon {

using nlohmann::json;

namespace {

// A prepared statement that finalizes itself.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    rc_ = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr);
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  [[nodiscard]] bool ok() const { return rc_ == SQLITE_OK; }
  Statement& bind(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Statement& bind(int i, std::int64_t v) {
    sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  Statement& bindNull(int i) {
    sqlite3_bind_null(stmt_, i);
    return *this;
  }
  int step() { return sqlite3_step(stmt_); }
  std::string text(int col) const {
    const auto* p = sqlite3_column_text(stmt_, col);
    return p ? reinterpret_cast<const char*>(p) : "";
  }
  std::int64_t integer(int col) const { return sqlite3_column_int64(stmt_, col); }
  bool isNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  Error error(const std::string& what) const {
    return Error{ErrorCode::kIo, fmt::format("journal: {}: {}", what, sqlite3_errmsg(db_))};
  }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  int rc_ = SQLITE_ERROR;
};

constexpr const char* kTaskColumns =
    "id, seq, state, phase, spec_json, report_json, created_at, started_at, finished_at, "
    "idempotency_key, request_fingerprint, cancel_requested, requeued_from";

Expected<api::TaskRecord> readTask(const Statement& s) {
  api::TaskRecord t;
  t.id = s.text(0);
  t.seq = s.integer(1);
  t.state = engine::taskStateFromString(s.text(2)).value_or(engine::TaskState::kFailed);
  t.phase = engine::phaseFromString(s.text(3)).value_or(engine::Phase::kQueued);
  const json spec = json::parse(s.text(4), nullptr, false);
  auto parsed = api::taskSpecFromJson(spec);
  if (!parsed) return std::unexpected(parsed.error().withContext("journal task " + t.id));
  t.spec = *parsed;
  const json report = json::parse(s.text(5), nullptr, false);
  auto rep = api::taskReportFromJson(report);
  if (!rep) return std::unexpected(rep.error().withContext("journal task " + t.id));
  t.report = *rep;
  t.report.state = t.state;
  t.created_at = s.text(6);
  t.started_at = s.text(7);
  t.finished_at = s.text(8);
  if (!s.isNull(9)) t.idempotency_key = s.text(9);
  t.request_fingerprint = s.text(10);
  t.cancel_requested = s.integer(11) != 0;
  t.requeued_from = s.text(12);
  return t;
}

}  // namespace

Expected<std::unique_ptr<Journal>> Journal::open(const std::string& path) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    const std::string why = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    return fail(ErrorCode::kIo, fmt::format("cannot open journal '{}': {}", path, why));
  }
  std::unique_ptr<Journal> j(new Journal(db));
  sqlite3_busy_timeout(db, 5000);
  for (const char* sql :
       {"PRAGMA journal_mode=WAL;", "PRAGMA synchronous=FULL;", "PRAGMA foreign_keys=ON;",
        "CREATE TABLE IF NOT EXISTS tasks ("
        "  seq INTEGER PRIMARY KEY AUTOINCREMENT,"
        "  id TEXT UNIQUE,"
        "  state TEXT NOT NULL, phase TEXT NOT NULL, priority INTEGER NOT NULL,"
        "  spec_json TEXT NOT NULL, report_json TEXT NOT NULL,"
        "  created_at TEXT NOT NULL, started_at TEXT NOT NULL DEFAULT '',"
        "  finished_at TEXT NOT NULL DEFAULT '',"
        "  idempotency_key TEXT UNIQUE, request_fingerprint TEXT NOT NULL DEFAULT '',"
        "  cancel_requested INTEGER NOT NULL DEFAULT 0);",
        "CREATE INDEX IF NOT EXISTS tasks_by_state ON tasks(state, priority, seq);",
        "CREATE TABLE IF NOT EXISTS events ("
        "  id INTEGER PRIMARY KEY AUTOINCREMENT, type TEXT NOT NULL, task_id TEXT NOT NULL,"
        "  data_json TEXT NOT NULL, at TEXT NOT NULL);",
        "CREATE TABLE IF NOT EXISTS swaps ("
        "  id INTEGER PRIMARY KEY AUTOINCREMENT, slot TEXT, path TEXT, from_version TEXT,"
        "  to_version TEXT, ok INTEGER, stage TEXT, message TEXT, at TEXT);",
        "CREATE TABLE IF NOT EXISTS cell_state ("
        "  key TEXT PRIMARY KEY, value TEXT NOT NULL, at TEXT NOT NULL);"}) {
    if (auto ok = j->exec(sql); !ok) {
      return std::unexpected(ok.error().withContext(path));
    }
  }
  // Journals written before requeues were idempotent lack the column.
  bool has_requeued_from = false;
  {
    Statement cols(db, "PRAGMA table_info(tasks)");
    while (cols.step() == SQLITE_ROW) has_requeued_from |= cols.text(1) == "requeued_from";
  }
  if (!has_requeued_from) {
    if (auto ok = j->exec("ALTER TABLE tasks ADD COLUMN requeued_from TEXT;"); !ok) {
      return std::unexpected(ok.error().withContext(path));
    }
  }
  if (auto ok = j->exec("CREATE UNIQUE INDEX IF NOT EXISTS tasks_by_requeued_from ON "
                        "tasks(requeued_from);");
      !ok) {
    return std::unexpected(ok.error().withContext(path));
  }
  return j;
}

Journal::~Journal() { sqlite3_close(db_); }

Expected<void> Journal::exec(const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    std::string why = err ? err : "unknown";
    sqlite3_free(err);
    return fail(ErrorCode::kIo, fmt::format("journal: {} ({})", why, sql.substr(0, 60)));
  }
  return {};
}

Expected<Journal::InsertResult> Journal::insertTask(api::TaskRecord task, int max_queued) {
  std::lock_guard lock(mutex_);
  // The same request again (a reused key, a second requeue of one task) is answered with the
  // task the first one made.
  for (const auto& [column, value] :
       {std::pair{"idempotency_key", task.idempotency_key.value_or("")},
        std::pair{"requeued_from", task.requeued_from}}) {
    if (value.empty()) continue;
    Statement q(db_,
                fmt::format("SELECT {} FROM tasks WHERE {} = ?1", kTaskColumns, column).c_str());
    q.bind(1, value);
    if (q.step() == SQLITE_ROW) {
      auto existing = readTask(q);
      if (!existing) return std::unexpected(existing.error());
      return InsertResult{*existing, false};
    }
  }
  if (max_queued > 0) {
    Statement c(db_, "SELECT COUNT(*) FROM tasks WHERE state = 'queued'");
    if (c.step() != SQLITE_ROW) return std::unexpected(c.error("counting queued tasks"));
    if (c.integer(0) >= max_queued) {
      return fail(ErrorCode::kResourceExhausted,
                  fmt::format("the queue is full ({} tasks queued, api.limits.max_queued_tasks); "
                              "retry once some have run",
                              c.integer(0)));
    }
  }
  if (auto ok = exec("BEGIN IMMEDIATE;"); !ok) return std::unexpected(ok.error());
  Statement ins(db_,
                "INSERT INTO tasks (state, phase, priority, spec_json, report_json, created_at, "
                "idempotency_key, request_fingerprint, requeued_from) VALUES (?1, ?2, ?3, ?4, ?5, "
                "?6, ?7, ?8, ?9)");
  ins.bind(1, std::string(engine::toString(task.state)))
      .bind(2, std::string(engine::toString(task.phase)))
      .bind(3, static_cast<std::int64_t>(task.spec.priority))
      .bind(4, api::dumpJson(api::toJson(task.spec)))
      .bind(5, api::dumpJson(api::toJson(task.report)))
      .bind(6, task.created_at)
      .bind(8, task.request_fingerprint);
  if (task.idempotency_key) {
    ins.bind(7, *task.idempotency_key);
  } else {
    ins.bindNull(7);
  }
  if (!task.requeued_from.empty()) {
    ins.bind(9, task.requeued_from);
  } else {
    ins.bindNull(9);
  }
  if (ins.step() != SQLITE_DONE) {
    auto e = ins.error("inserting a task");
    exec("ROLLBACK;");
    return std::unexpected(e);
  }
  task.seq = sqlite3_last_insert_rowid(db_);
  task.id = fmt::format("t-{}", task.seq);
  Statement name(db_, "UPDATE tasks SET id = ?1 WHERE seq = ?2");
  name.bind(1, task.id).bind(2, task.seq);
  if (name.step() != SQLITE_DONE) {
    auto e = name.error("naming a task");
    exec("ROLLBACK;");
    return std::unexpected(e);
  }
  if (auto ok = exec("COMMIT;"); !ok) return std::unexpected(ok.error());
  return InsertResult{task, true};
}

Expected<void> Journal::updateTask(const api::TaskRecord& t) {
  std::lock_guard lock(mutex_);
  Statement s(db_,
              "UPDATE tasks SET state = ?1, phase = ?2, report_json = ?3, started_at = ?4, "
              "finished_at = ?5, cancel_requested = ?6 WHERE id = ?7");
  s.bind(1, std::string(engine::toString(t.state)))
      .bind(2, std::string(engine::toString(t.phase)))
      .bind(3, api::dumpJson(api::toJson(t.report)))
      .bind(4, t.started_at)
      .bind(5, t.finished_at)
      .bind(6, static_cast<std::int64_t>(t.cancel_requested ? 1 : 0))
      .bind(7, t.id);
  if (s.step() != SQLITE_DONE) return std::unexpected(s.error("updating task " + t.id));
  if (sqlite3_changes(db_) != 1) {
    return fail(ErrorCode::kNotFound, fmt::format("journal: no task '{}' to update", t.id));
  }
  return {};
}

Expected<std::optional<api::TaskRecord>> Journal::task(const std::string& id) {
  std::lock_guard lock(mutex_);
  Statement q(db_, fmt::format("SELECT {} FROM tasks WHERE id = ?1", kTaskColumns).c_str());
  q.bind(1, id);
  if (q.step() != SQLITE_ROW) return std::optional<api::TaskRecord>{};
  auto t = readTask(q);
  if (!t) return std::unexpected(t.error());
  return std::optional<api::TaskRecord>(*t);
}

Expected<std::vector<api::TaskRecord>> Journal::tasks(std::optional<engine::TaskState> state,
                                                      int limit) {
  std::lock_guard lock(mutex_);
  const std::string sql =
      state ? fmt::format("SELECT {} FROM tasks WHERE state = ?1 ORDER BY seq DESC LIMIT ?2",
                          kTaskColumns)
            : fmt::format("SELECT {} FROM tasks ORDER BY seq DESC LIMIT ?2", kTaskColumns);
  Statement q(db_, sql.c_str());
  if (state) q.bind(1, std::string(engine::toString(*state)));
  q.bind(2, static_cast<std::int64_t>(limit));
  std::vector<api::TaskRecord> out;
  while (q.step() == SQLITE_ROW) {
    auto t = readTask(q);
    if (!t) return std::unexpected(t.error());
    out.push_back(*t);
  }
  return out;
}

Expected<std::vector<api::TaskRecord>> Journal::queuedTasks() {
  std::lock_guard lock(mutex_);
  Statement q(db_, fmt::format("SELECT {} FROM tasks WHERE state = 'queued' ORDER BY priority "
                               "DESC, seq ASC",
                               kTaskColumns)
                       .c_str());
  std::vector<api::TaskRecord> out;
  while (q.step() == SQLITE_ROW) {
    auto t = readTask(q);
    if (!t) return std::unexpected(t.error());
    out.push_back(*t);
  }
  return out;
}

Expected<api::EventRecord> Journal::appendEvent(api::EventRecord e) {
  std::lock_guard lock(mutex_);
  if (e.at.empty()) e.at = api::nowRfc3339();
  Statement s(db_, "INSERT INTO events (type, task_id, data_json, at) VALUES (?1, ?2, ?3, ?4)");
  s.bind(1, e.type)
      .bind(2, e.task_id)
      .bind(3, e.data_json.empty() ? "{}" : e.data_json)
      .bind(4, e.at);
  if (s.step() != SQLITE_DONE) return std::unexpected(s.error("appending an event"));
  e.id = sqlite3_last_insert_rowid(db_);
  return e;
}

Expected<std::vector<api::EventRecord>> Journal::eventsAfter(std::int64_t after_id, int limit) {
  std::lock_guard lock(mutex_);
  Statement q(db_,
              "SELECT id, type, task_id, data_json, at FROM events WHERE id > ?1 ORDER BY "
              "id ASC LIMIT ?2");
  q.bind(1, after_id).bind(2, static_cast<std::int64_t>(limit));
  std::vector<api::EventRecord> out;
  while (q.step() == SQLITE_ROW) {
    out.push_back({q.integer(0), q.text(1), q.text(2), q.text(3), q.text(4)});
  }
  return out;
}

Expected<std::int64_t> Journal::lastEventId() {
  std::lock_guard lock(mutex_);
  Statement q(db_, "SELECT COALESCE(MAX(id), 0) FROM events");
  if (q.step() != SQLITE_ROW) return std::unexpected(q.error("reading the last event id"));
  return q.integer(0);
}

Expected<std::int64_t> Journal::firstEventId() {
  std::lock_guard lock(mutex_);
  Statement q(db_, "SELECT COALESCE(MIN(id), 0) FROM events");
  if (q.step() != SQLITE_ROW) return std::unexpected(q.error("reading the first event id"));
  return q.integer(0);
}

Expected<void> Journal::setEstopLatch(const std::string& reason, const std::string& at) {
  std::lock_guard lock(mutex_);
  Statement s(db_,
              "INSERT INTO cell_state (key, value, at) VALUES ('estop', ?1, ?2) "
              "ON CONFLICT(key) DO UPDATE SET value = excluded.value, at = excluded.at");
  s.bind(1, reason).bind(2, at);
  if (s.step() != SQLITE_DONE) return std::unexpected(s.error("latching the e-stop"));
  return {};
}

Expected<void> Journal::clearEstopLatch() {
  std::lock_guard lock(mutex_);
  Statement s(db_, "DELETE FROM cell_state WHERE key = 'estop'");
  if (s.step() != SQLITE_DONE) return std::unexpected(s.error("clearing the e-stop latch"));
  return {};
}

Expected<std::optional<std::string>> Journal::estopLatch() {
  std::lock_guard lock(mutex_);
  Statement q(db_, "SELECT value FROM cell_state WHERE key = 'estop'");
  if (q.step() == SQLITE_ROW) return std::optional<std::string>(q.text(0));
  return std::optional<std::string>{};
}

Expected<Journal::Pruned> Journal::prune(const std::string& events_before, int max_events,
                                         const std::string& keys_before) {
  std::lock_guard lock(mutex_);
  Pruned out;
  Statement old(db_,
                "DELETE FROM events WHERE at < ?1 AND task_id NOT IN "
                "(SELECT id FROM tasks WHERE state IN ('queued', 'running'))");
  old.bind(1, events_before);
  if (old.step() != SQLITE_DONE) return std::unexpected(old.error("pruning old events"));
  out.events += sqlite3_changes(db_);
  Statement many(db_, "DELETE FROM events WHERE id <= (SELECT MAX(id) FROM events) - ?1");
  many.bind(1, static_cast<std::int64_t>(max_events));
  if (many.step() != SQLITE_DONE) return std::unexpected(many.error("pruning excess events"));
  out.events += sqlite3_changes(db_);
  Statement keys(db_,
                 "UPDATE tasks SET idempotency_key = NULL WHERE idempotency_key IS NOT NULL "
                 "AND created_at < ?1");
  keys.bind(1, keys_before);
  if (keys.step() != SQLITE_DONE) return std::unexpected(keys.error("pruning idempotency keys"));
  out.keys = sqlite3_changes(db_);
  return out;
}

Expected<std::vector<api::TaskRecord>> Journal::interruptRunningTasks(const std::string& reason) {
  auto running = tasks(engine::TaskState::kRunning, 1000);
  if (!running) return std::unexpected(running.error());
  for (auto& t : *running) {
    t.state = engine::TaskState::kInterrupted;
    t.report.state = t.state;
    t.report.failure_reason = reason;
    t.finished_at = api::nowRfc3339();
    if (auto ok = updateTask(t); !ok) return std::unexpected(ok.error());
  }
  return *running;
}

Expected<void> Journal::recordSwap(const api::SwapView& w) {
  std::lock_guard lock(mutex_);
  Statement s(db_,
              "INSERT INTO swaps (slot, path, from_version, to_version, ok, stage, message, "
              "at) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
  s.bind(1, w.slot)
      .bind(2, w.path)
      .bind(3, w.from_version)
      .bind(4, w.to_version)
      .bind(5, static_cast<std::int64_t>(w.ok ? 1 : 0))
      .bind(6, w.stage)
      .bind(7, w.message)
      .bind(8, w.at);
  if (s.step() != SQLITE_DONE) return std::unexpected(s.error("recording a plugin swap"));
  return {};
}

Expected<std::vector<api::SwapView>> Journal::swaps(int limit) {
  std::lock_guard lock(mutex_);
  Statement q(db_,
              "SELECT slot, path, from_version, to_version, ok, stage, message, at FROM "
              "swaps ORDER BY id DESC LIMIT ?1");
  q.bind(1, static_cast<std::int64_t>(limit));
  std::vector<api::SwapView> out;
  while (q.step() == SQLITE_ROW) {
    api::SwapView w;
    w.slot = q.text(0);
    w.path = q.text(1);
    w.from_version = q.text(2);
    w.to_version = q.text(3);
    w.ok = q.integer(4) != 0;
    w.stage = q.text(5);
    w.message = q.text(6);
    w.at = q.text(7);
    out.push_back(w);
  }
  return out;
}

}  // namespace rfgrasp::daemon
