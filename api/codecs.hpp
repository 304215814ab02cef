#pragma once
// JSON codecs of the API's resources (nlohmann-json). Parsing a client's request validates it:
// an error names the field and what it must be.

#include <chrono>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "api/model.hpp"
#include "core/common/error.hpp"

namespace rfgrasp::api {

/// A task request body: {"kind": "retrieve", "epc": "...", "bin": "...", "priority": 0, ...}.
Expected<engine::TaskSpec> parseTaskRequest(const std::string& body);

nlohmann::json toJson(const engine::TaskSpec& spec);
Expected<engine::TaskSpec> taskSpecFromJson(const nlohmann::json& j);
nlohmann::json toJson(const engine::TaskReport& report);
/// {"exploring_m", "grasp_view_m", "grasping_m", "set_aside_m", "placing_m", "home_m"}; a
/// missing part reads as 0.
nlohmann::json toJson(const engine::TravelBreakdown& travel);
engine::TravelBreakdown travelBreakdownFromJson(const nlohmann::json& j);
Expected<engine::TaskReport> taskReportFromJson(const nlohmann::json& j);
nlohmann::json toJson(const TaskRecord& task);
nlohmann::json toJson(const EventRecord& event);
nlohmann::json toJson(const CellStatus& cell);
nlohmann::json toJson(const Capabilities& c);
nlohmann::json toJson(const PluginStatus& plugin);
nlohmann::json toJson(const SwapView& swap);
nlohmann::json toJson(const engine::InventoryEntry& tag);
/// A point as [x, y, z] (every position the API writes).
nlohmann::json toJson(const geometry::Vec3& p);

/// Serializes for the wire: invalid UTF-8 in strings becomes U+FFFD instead of an exception.
/// Everything the API and the journal write goes through this.
std::string dumpJson(const nlohmann::json& j);

/// An RFC 7807 problem document: {"type", "title", "status", "detail"}.
std::string problemJson(int status, const std::string& title, const std::string& detail);

/// HTTP status for an error code (400, 404, 409, 422, 429, 503, 500, ...).
int httpStatus(ErrorCode code);

/// Current UTC time in RFC 3339 with milliseconds.
std::string nowRfc3339();
/// A time in the same form (the journal compares these as text).
std::string rfc3339(std::chrono::system_clock::time_point t);

}  // namespace rfgrasp::api
