#include "api/codecs.hpp"

#include <fmt/format.h>

#include <chrono>
#include <ctime>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace rfgrasp::api {

using nlohmann::json;

const char* toString(CellMode mode) {
  switch (mode) {
    case CellMode::kIdle:
      return "idle";
    case CellMode::kBusy:
      return "busy";
    case CellMode::kFault:
      return "fault";
    case CellMode::kEmergencyStop:
      return "estop";
  }
  return "unknown";
}

json toJson(const geometry::Vec3& p) { return json::array({p.x(), p.y(), p.z()}); }

namespace {

Expected<geometry::Vec3> vec3From(const json& j, const char* field) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() ||
      !j[2].is_number()) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("{}: expected [x, y, z] in metres", field));
  }
  return geometry::Vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}

// An integer field within [lo, hi]. JSON numbers past int64 (or fractional ones) are refused
// before any conversion, so that nothing is truncated on the way in.
Expected<void> integerField(const json& j, const char* field, std::int64_t lo, std::int64_t hi,
                            const char* meaning, int& out) {
  if (!j.contains(field)) return {};
  const json& v = j[field];
  auto outOfRange = [&] {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("{}: expected an integer in [{}, {}]{}{}", field, lo, hi,
                            *meaning ? " " : "", meaning));
  };
  if (v.is_number_unsigned()) {
    if (v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi)) return outOfRange();
  } else if (!v.is_number_integer()) {
    return outOfRange();
  }
  const std::int64_t x = v.get<std::int64_t>();
  if (x < lo || x > hi) return outOfRange();
  out = static_cast<int>(x);
  return {};
}

}  // namespace

std::string dumpJson(const json& j) {
  // Text that is not UTF-8 (an echoed header, a journaled key from an older build) is served
  // with U+FFFD in its place rather than thrown on.
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

Expected<engine::TaskSpec> taskSpecFromJson(const json& j) {
  if (!j.is_object()) {
    return fail(ErrorCode::kInvalidArgument, "the body must be a JSON object");
  }
  static const std::vector<std::string> kKnown = {"kind",
                                                  "epc",
                                                  "class",
                                                  "bin",
                                                  "place_position",
                                                  "priority",
                                                  "max_grasp_attempts",
                                                  "max_exploration_m"};
  for (const auto& [key, value] : j.items()) {
    if (std::find(kKnown.begin(), kKnown.end(), key) == kKnown.end()) {
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("{}: unknown field (known: kind, epc, class, bin, place_position, "
                              "priority, max_grasp_attempts, max_exploration_m)",
                              key));
    }
  }
  engine::TaskSpec s;
  if (!j.contains("kind") || !j["kind"].is_string()) {
    return fail(ErrorCode::kInvalidArgument,
                "kind: required, one of \"retrieve\", \"sort\", \"inventory\"");
  }
  auto kind = engine::taskKindFromString(j["kind"].get<std::string>());
  if (!kind) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("kind: expected \"retrieve\", \"sort\" or \"inventory\", got \"{}\"",
                            j["kind"].get<std::string>()));
  }
  s.kind = *kind;
  auto str = [&](const char* field, std::string& out) -> Expected<void> {
    if (!j.contains(field)) return {};
    if (!j[field].is_string()) {
      return fail(ErrorCode::kInvalidArgument, fmt::format("{}: expected a string", field));
    }
    out = j[field].get<std::string>();
    if (out.size() > 128) {
      return fail(ErrorCode::kInvalidArgument, fmt::format("{}: at most 128 characters", field));
    }
    return {};
  };
  for (auto [field, out] : {std::pair{"epc", &s.epc_hex}, std::pair{"class", &s.class_name},
                            std::pair{"bin", &s.bin}}) {
    if (auto ok = str(field, *out); !ok) return std::unexpected(ok.error());
  }
  for (auto& c : s.epc_hex) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (j.contains("place_position")) {
    auto p = vec3From(j["place_position"], "place_position");
    if (!p) return std::unexpected(p.error());
    s.place_p_W = *p;
  }
  if (auto ok = integerField(j, "priority", engine::kMinPriority, engine::kMaxPriority,
                             "(higher runs first)", s.priority);
      !ok) {
    return std::unexpected(ok.error());
  }
  if (auto ok = integerField(j, "max_grasp_attempts", engine::kMinGraspAttempts,
                             engine::kMaxGraspAttempts, "", s.max_grasp_attempts);
      !ok) {
    return std::unexpected(ok.error());
  }
  if (j.contains("max_exploration_m")) {
    if (!j["max_exploration_m"].is_number()) {
      return fail(ErrorCode::kInvalidArgument, "max_exploration_m: expected a number of metres");
    }
    s.max_exploration_m = j["max_exploration_m"].get<double>();
  }
  if (auto ok = engine::validate(s); !ok) return std::unexpected(ok.error());
  return s;
}

Expected<engine::TaskSpec> parseTaskRequest(const std::string& body) {
  json j = json::parse(body, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) {
    return fail(ErrorCode::kParse, "the body is not valid JSON");
  }
  return taskSpecFromJson(j);
}

json toJson(const engine::TaskSpec& s) {
  json j{{"kind", engine::toString(s.kind)},
         {"priority", s.priority},
         {"max_grasp_attempts", s.max_grasp_attempts},
         {"max_exploration_m", s.max_exploration_m}};
  if (!s.epc_hex.empty()) j["epc"] = s.epc_hex;
  if (!s.class_name.empty()) j["class"] = s.class_name;
  if (!s.bin.empty()) j["bin"] = s.bin;
  if (s.place_p_W) j["place_position"] = toJson(*s.place_p_W);
  return j;
}

json toJson(const engine::InventoryEntry& t) {
  json sigma = json::array();
  for (int r = 0; r < 3; ++r) {
    sigma.push_back(json::array({t.Sigma_p(r, 0), t.Sigma_p(r, 1), t.Sigma_p(r, 2)}));
  }
  return json{{"epc", t.epc_hex},    {"class", t.class_name},      {"position", toJson(t.p_W)},
              {"covariance", sigma}, {"read_count", t.read_count}, {"last_seen_s", t.last_seen_s}};
}

json toJson(const engine::TravelBreakdown& t) {
  json j = json::object();
  for (const auto& [name, part] : engine::kTravelParts) j[name] = t.*part;
  return j;
}

engine::TravelBreakdown travelBreakdownFromJson(const json& j) {
  engine::TravelBreakdown t;
  for (const auto& [name, part] : engine::kTravelParts) t.*part = j.value(name, 0.0);
  return t;
}

json toJson(const engine::TaskReport& r) {
  json phases = json::array();
  for (const auto& p : r.phases) {
    phases.push_back(
        {{"phase", engine::toString(p.phase)}, {"start_s", p.start_s}, {"end_s", p.end_s}});
  }
  json items = json::array();
  for (const auto& i : r.items) {
    json it{{"epc", i.epc_hex}, {"placed", i.placed}, {"grasp_attempts", i.grasp_attempts}};
    if (!i.failure_reason.empty()) it["failure_reason"] = i.failure_reason;
    items.push_back(it);
  }
  json inventory = json::array();
  for (const auto& t : r.inventory) inventory.push_back(toJson(t));
  json j{{"traveled_m", r.traveled_m},
         {"exploration_m", r.exploration_m},
         {"traveled_until_grasp_m", r.traveled_until_grasp_m},
         {"until_grasp", toJson(r.until_grasp)},
         {"grasp_attempts", r.grasp_attempts},
         {"grasp_successes", r.grasp_successes},
         {"grasps_lifted", r.grasps_lifted},
         {"phases", phases},
         {"items", items},
         {"inventory", inventory}};
  if (!r.failure_reason.empty()) j["failure_reason"] = r.failure_reason;
  return j;
}

namespace {

// An int from a stored number, checked: a number past int, or with a fraction, is refused rather
// than converted (a double out of range converts to int with undefined behaviour).
int storedInt(const json& v) {
  if (v.is_number_integer() && !v.is_number_unsigned()) {
    const auto x = v.get<std::int64_t>();
    if (x >= std::numeric_limits<int>::min() && x <= std::numeric_limits<int>::max()) {
      return static_cast<int>(x);
    }
  } else if (v.is_number_unsigned() &&
             v.get<std::uint64_t>() <=
                 static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
    return static_cast<int>(v.get<std::uint64_t>());
  }
  throw std::out_of_range("expected an integer in the range of int, got " + dumpJson(v));
}

int storedInt(const json& j, const char* key, int fallback) {
  return j.contains(key) ? storedInt(j.at(key)) : fallback;
}

}  // namespace

Expected<engine::TaskReport> taskReportFromJson(const json& j) {
  engine::TaskReport r;
  try {
    r.traveled_m = j.value("traveled_m", 0.0);
    r.exploration_m = j.value("exploration_m", 0.0);
    r.traveled_until_grasp_m = j.value("traveled_until_grasp_m", 0.0);
    r.until_grasp = travelBreakdownFromJson(j.value("until_grasp", json::object()));
    r.grasp_attempts = storedInt(j, "grasp_attempts", 0);
    r.grasp_successes = storedInt(j, "grasp_successes", 0);
    r.grasps_lifted = storedInt(j, "grasps_lifted", 0);
    r.failure_reason = j.value("failure_reason", std::string());
    for (const auto& p : j.value("phases", json::array())) {
      r.phases.push_back({engine::phaseFromString(p.at("phase").get<std::string>())
                              .value_or(engine::Phase::kQueued),
                          p.at("start_s").get<double>(), p.at("end_s").get<double>()});
    }
    for (const auto& i : j.value("items", json::array())) {
      r.items.push_back({i.at("epc").get<std::string>(), i.at("placed").get<bool>(),
                         storedInt(i.at("grasp_attempts")),
                         i.value("failure_reason", std::string())});
    }
    for (const auto& t : j.value("inventory", json::array())) {
      engine::InventoryEntry e;
      e.epc_hex = t.at("epc").get<std::string>();
      e.class_name = t.value("class", std::string());
      // at(): a stored row of the wrong shape throws (caught below), where [] would read past it.
      const auto p = t.at("position");
      e.p_W = geometry::Vec3(p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>());
      const auto s = t.at("covariance");
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) e.Sigma_p(a, b) = s.at(a).at(b).get<double>();
      e.read_count = storedInt(t.at("read_count"));
      e.last_seen_s = t.at("last_seen_s").get<double>();
      r.inventory.push_back(e);
    }
  } catch (const std::exception& e) {
    // The journal wrote these; a failure means a corrupt row, reported with the parser's words
    // (json::exception, or storedInt's out_of_range).
    return fail(ErrorCode::kParse, std::string("stored task report is malformed: ") + e.what());
  }
  return r;
}

json toJson(const TaskRecord& t) {
  json j{{"id", t.id},
         {"kind", engine::toString(t.spec.kind)},
         {"state", engine::toString(t.state)},
         {"phase", engine::toString(t.phase)},
         {"spec", toJson(t.spec)},
         {"created_at", t.created_at},
         {"cancel_requested", t.cancel_requested},
         {"report", toJson(t.report)}};
  if (!t.started_at.empty()) j["started_at"] = t.started_at;
  if (!t.finished_at.empty()) j["finished_at"] = t.finished_at;
  if (!t.report.failure_reason.empty()) j["failure_reason"] = t.report.failure_reason;
  if (t.idempotency_key) j["idempotency_key"] = *t.idempotency_key;
  if (!t.requeued_from.empty()) j["requeued_from"] = t.requeued_from;
  return j;
}

json toJson(const EventRecord& e) {
  json data = json::parse(e.data_json.empty() ? "{}" : e.data_json, nullptr, false);
  if (data.is_discarded()) data = json::object();
  json j{{"id", e.id}, {"type", e.type}, {"at", e.at}, {"data", data}};
  if (!e.task_id.empty()) j["task_id"] = e.task_id;
  return j;
}

json toJson(const CellStatus& c) {
  json j{
      {"name", c.name},
      {"hardware", c.hardware},
      {"mode", toString(c.mode)},
      {"q_rad", c.q_rad},
      {"gripper", {{"width_m", c.gripper_width_m}, {"object_detected", c.gripper_object_detected}}},
      {"queued_tasks", c.queued_tasks}};
  if (!c.fault.empty()) j["fault"] = c.fault;
  if (!c.running_task.empty()) j["running_task"] = c.running_task;
  return j;
}

json toJson(const PluginStatus& p) {
  json j{{"slot", p.slot},
         {"loaded", p.loaded},
         {"name", p.name},
         {"version", p.version},
         {"build_id", p.build_id},
         {"path", p.path},
         {"healthy", p.problem.empty()}};
  if (!p.problem.empty()) j["problem"] = p.problem;
  return j;
}

json toJson(const Capabilities& c) {
  json bins = json::array();
  for (const auto& b : c.bins) bins.push_back({{"name", b.name}, {"drop_p_W", b.drop_p_W}});
  json plugins = json::array();
  for (const auto& p : c.plugins) plugins.push_back(toJson(p));
  return json{{"daemon", {{"name", "rfgraspd"}, {"version", c.daemon_version}}},
              {"cell", {{"name", c.cell_name}, {"hardware", c.hardware}}},
              {"task_kinds", c.task_kinds},
              {"bins", bins},
              {"default_bin", c.default_bin},
              {"classes", c.classes},
              {"workspace",
               {{"min_W", c.workspace_min_W},
                {"max_W", c.workspace_max_W},
                {"table_height_m", c.table_height_m}}},
              {"task_limits",
               {{"priority", {{"min", c.min_priority}, {"max", c.max_priority}}},
                {"max_grasp_attempts",
                 {{"min", c.min_grasp_attempts},
                  {"max", c.max_grasp_attempts},
                  {"default", c.default_grasp_attempts}}},
                {"max_exploration_m", {{"default", c.default_exploration_m}}}}},
              {"api_limits",
               {{"max_body_bytes", c.max_body_bytes},
                {"max_queued_tasks", c.max_queued_tasks},
                {"max_event_subscribers", c.max_event_subscribers}}},
              {"plugins", plugins}};
}

json toJson(const SwapView& s) {
  return json{{"slot", s.slot},
              {"path", s.path},
              {"from_version", s.from_version},
              {"to_version", s.to_version},
              {"ok", s.ok},
              {"stage", s.stage},
              {"message", s.message},
              {"at", s.at}};
}

std::string problemJson(int status, const std::string& title, const std::string& detail) {
  return dumpJson(
      json{{"type", "about:blank"}, {"title", title}, {"status", status}, {"detail", detail}});
}

int httpStatus(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument:
      return 422;
    case ErrorCode::kParse:
      return 400;
    case ErrorCode::kNotFound:
      return 404;
    case ErrorCode::kUnreachable:
      return 422;
    case ErrorCode::kFailedPrecondition:
      return 409;
    case ErrorCode::kUnavailable:
      return 503;
    case ErrorCode::kIo:
      return 500;
    case ErrorCode::kInternal:
      return 500;
    case ErrorCode::kResourceExhausted:
      return 429;
    case ErrorCode::kRejected:
      return 400;
  }
  return 500;
}

std::string nowRfc3339() { return rfc3339(std::chrono::system_clock::now()); }

std::string rfc3339(std::chrono::system_clock::time_point now) {
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch());
  const std::time_t secs = static_cast<std::time_t>(ms.count() / 1000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  return fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}.{:03}Z", tm.tm_year + 1900, tm.tm_mon + 1,
                     tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, ms.count() % 1000);
}

}  // namespace rfgrasp::api
