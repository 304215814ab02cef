#pragma once
// What rfgraspd publishes on DDS, as plain structs (no Fast DDS types): one per IDL message in
// msg/*.idl, field for field, and the conversions from the API's resources. publisher.hpp
// writes these; subscriber.hpp reads them back (tests, the echo tool, a bridge).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "api/model.hpp"

namespace rfgrasp::api::dds {

/// builtin_interfaces/msg/Time: seconds and nanoseconds since the Unix epoch (UTC).
struct RosTime {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  /// From seconds since the epoch (what the cell's clock gives).
  static RosTime fromSeconds(double seconds);
  /// From the API's RFC 3339 UTC times ("2024-05-01T10:00:00.250Z"); zero for text that is not
  /// one.
  static RosTime fromRfc3339(const std::string& text);
  bool operator==(const RosTime&) const = default;
};

/// rfgrasp_msgs/msg/TaskEvent: one event of the daemon's event stream.
struct TaskEventMsg {
  std::string cell_id;
  std::int64_t seq = 0;   ///< the journal's event id (the SSE id)
  std::string type;       ///< "task.phase", "task.finished", "cell.estop", ...
  std::string task_id;    ///< empty for cell and plugin events
  std::string task_kind;  ///< the data's "kind" when it has one
  std::string state;      ///< the data's "state" when it has one
  std::string phase;      ///< the data's "phase" when it has one
  std::string message;    ///< the data's "reason" (or "failure_reason") when it has one
  std::string data_json;  ///< the whole data object, as REST serves it
  std::string at;         ///< RFC 3339 UTC, when journaled
  RosTime stamp;          ///< the same instant as builtin_interfaces/Time
  bool operator==(const TaskEventMsg&) const = default;
};

/// rfgrasp_msgs/msg/PluginVersion.
struct PluginVersionMsg {
  std::string slot, name, version, build_id;
  bool loaded = false;
  bool operator==(const PluginVersionMsg&) const = default;
};

/// rfgrasp_msgs/msg/CellState.
struct CellStateMsg {
  std::string cell_id;
  std::string name, hardware;
  std::string mode;  ///< idle | busy | fault | estop
  std::string fault;
  std::string running_task;
  std::int32_t queued_tasks = 0;
  std::vector<double> q_rad;
  double gripper_width_m = 0.0;
  bool gripper_object_detected = false;
  std::vector<PluginVersionMsg> plugins;
  std::string at;  ///< RFC 3339 UTC, when sampled
  RosTime stamp;   ///< the same instant as builtin_interfaces/Time
  /// Equal in everything but the sample time (what "the state changed" means).
  [[nodiscard]] bool sameStateAs(const CellStateMsg& other) const;
  bool operator==(const CellStateMsg&) const = default;
};

/// rfgrasp_msgs/msg/TagPosition.
struct TagPositionMsg {
  std::string epc;
  std::string class_name;
  std::array<double, 3> p_W_m{0.0, 0.0, 0.0};
  double sigma_m = 0.0;  ///< sqrt of the largest eigenvalue of the position covariance
  std::int32_t read_count = 0;
  bool operator==(const TagPositionMsg&) const = default;
};

/// rfgrasp_msgs/msg/TagInventory: the last successful inventory.
struct TagInventoryMsg {
  std::string cell_id;
  std::string task_id;
  std::vector<TagPositionMsg> tags;
  std::string at;
  RosTime stamp;  ///< the same instant as builtin_interfaces/Time
  bool operator==(const TagInventoryMsg&) const = default;
};

/// The event as published: the well-known data fields (kind, state, phase, reason) are lifted
/// out of data_json so that subscribers need no JSON parser for the common case. Data that is
/// not a JSON object leaves them empty.
TaskEventMsg toMessage(const EventRecord& event, const std::string& cell_id);
/// The cell as published; `at` is left for the caller (the sample time).
CellStateMsg toMessage(const CellStatus& cell, const std::vector<PluginStatus>& plugins,
                       const std::string& cell_id);
TagInventoryMsg toMessage(const std::vector<engine::InventoryEntry>& tags,
                          const std::string& task_id, const std::string& cell_id);

}  // namespace rfgrasp::api::dds
