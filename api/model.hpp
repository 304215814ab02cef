#pragma once
// The API's resources as plain structs (what openapi.yaml describes); codecs.hpp turns them into
// JSON. The daemon's journal stores these, the HTTP layer serves them.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/engine/task.hpp"

namespace rfgrasp::api {

struct TaskRecord {
  std::string id;  ///< server-assigned, "t-<n>"
  std::int64_t seq = 0;
  engine::TaskSpec spec;
  engine::TaskState state = engine::TaskState::kQueued;
  engine::Phase phase = engine::Phase::kQueued;
  std::string created_at, started_at, finished_at;  ///< RFC 3339 UTC; empty until it happens
  engine::TaskReport report;
  std::optional<std::string> idempotency_key;
  std::string request_fingerprint;  ///< hash of the request body, to detect key reuse
  std::string requeued_from;        ///< the task this one requeues; empty for a submitted one
  bool cancel_requested = false;
};

struct EventRecord {
  std::int64_t id = 0;  ///< monotonic, journaled: SSE ids and Last-Event-ID resume use it
  std::string type;     ///< "task.created", "task.phase", "task.finished", "cell.fault", ...
  std::string task_id;  ///< empty for cell events
  std::string data_json;
  std::string at;
};

enum class CellMode { kIdle, kBusy, kFault, kEmergencyStop };
const char* toString(CellMode mode);

struct CellStatus {
  std::string name;
  std::string hardware;  ///< "sim" or "real"
  CellMode mode = CellMode::kIdle;
  std::string fault;  ///< why the cell is in fault or e-stop
  std::vector<double> q_rad;
  double gripper_width_m = 0.0;
  bool gripper_object_detected = false;
  std::string running_task;  ///< id, empty when none
  int queued_tasks = 0;
};

struct PluginStatus {
  std::string slot;
  std::string name, version, build_id, path;
  bool loaded = false;
  std::string problem;  ///< why the slot is unhealthy (a call ran past its budget); empty: healthy
};

struct SwapView {
  std::string slot, path, from_version, to_version, stage, message, at;
  bool ok = false;
};

/// What the cell offers a client (GET /v1/capabilities): fixed at start-up but for the plugins.
struct Capabilities {
  std::string daemon_version;
  std::string cell_name;
  std::string hardware;  ///< "sim" or "real"
  std::vector<std::string> task_kinds;
  struct Bin {
    std::string name;
    std::array<double, 3> drop_p_W{};
  };
  std::vector<Bin> bins;
  std::string default_bin;
  std::vector<std::string> classes;  ///< the class catalog's, each once, in catalog order
  std::array<double, 3> workspace_min_W{}, workspace_max_W{};
  double table_height_m = 0.0;
  // What a task request may ask for.
  int min_priority = 0, max_priority = 0;
  int min_grasp_attempts = 0, max_grasp_attempts = 0, default_grasp_attempts = 0;
  double default_exploration_m = 0.0;
  // The API's limits.
  int max_body_bytes = 0, max_queued_tasks = 0, max_event_subscribers = 0;
  std::vector<PluginStatus> plugins;  ///< filled per request
};

}  // namespace rfgrasp::api
