#include "api/dds/messages.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>

namespace rfgrasp::api::dds {

namespace {

std::string stringField(const nlohmann::json& data, const char* key) {
  auto it = data.find(key);
  return it != data.end() && it->is_string() ? it->get<std::string>() : std::string();
}

}  // namespace

RosTime RosTime::fromSeconds(double seconds) {
  const double whole = std::floor(seconds);
  RosTime t;
  t.sec = static_cast<std::int32_t>(whole);
  t.nanosec =
      static_cast<std::uint32_t>(std::min(999999999.0, std::round((seconds - whole) * 1e9)));
  return t;
}

RosTime RosTime::fromRfc3339(const std::string& text) {
  std::tm tm{};
  int consumed = 0;
  if (std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d%n", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
                  &tm.tm_hour, &tm.tm_min, &tm.tm_sec, &consumed) != 6) {
    return {};
  }
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  double fraction = 0.0;
  std::size_t i = static_cast<std::size_t>(consumed);
  if (i < text.size() && text[i] == '.') {
    double scale = 0.1;
    for (++i; i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])); ++i) {
      fraction += scale * (text[i] - '0');
      scale *= 0.1;
    }
  }
  if (i >= text.size() || (text[i] != 'Z' && text[i] != 'z')) return {};  // UTC only
  const std::time_t secs = timegm(&tm);
  RosTime t;
  t.sec = static_cast<std::int32_t>(secs);
  t.nanosec = static_cast<std::uint32_t>(std::min(999999999.0, std::round(fraction * 1e9)));
  return t;
}

bool CellStateMsg::sameStateAs(const CellStateMsg& other) const {
  CellStateMsg a = *this;
  a.at = other.at;
  a.stamp = other.stamp;
  return a == other;
}

TaskEventMsg toMessage(const EventRecord& e, const std::string& cell_id) {
  TaskEventMsg m;
  m.cell_id = cell_id;
  m.seq = e.id;
  m.type = e.type;
  m.task_id = e.task_id;
  m.data_json = e.data_json.empty() ? "{}" : e.data_json;
  m.at = e.at;
  m.stamp = RosTime::fromRfc3339(e.at);
  const auto data = nlohmann::json::parse(m.data_json, nullptr, /*allow_exceptions=*/false);
  if (data.is_object()) {
    m.task_kind = stringField(data, "kind");
    m.state = stringField(data, "state");
    m.phase = stringField(data, "phase");
    m.message = stringField(data, "reason");
    if (m.message.empty()) m.message = stringField(data, "failure_reason");
  }
  return m;
}

CellStateMsg toMessage(const CellStatus& c, const std::vector<PluginStatus>& plugins,
                       const std::string& cell_id) {
  CellStateMsg m;
  m.cell_id = cell_id;
  m.name = c.name;
  m.hardware = c.hardware;
  m.mode = toString(c.mode);
  m.fault = c.fault;
  m.running_task = c.running_task;
  m.queued_tasks = c.queued_tasks;
  m.q_rad = c.q_rad;
  m.gripper_width_m = c.gripper_width_m;
  m.gripper_object_detected = c.gripper_object_detected;
  for (const auto& p : plugins) {
    m.plugins.push_back({p.slot, p.name, p.version, p.build_id, p.loaded});
  }
  return m;
}

TagInventoryMsg toMessage(const std::vector<engine::InventoryEntry>& tags,
                          const std::string& task_id, const std::string& cell_id) {
  TagInventoryMsg m;
  m.cell_id = cell_id;
  m.task_id = task_id;
  for (const auto& t : tags) {
    TagPositionMsg p;
    p.epc = t.epc_hex;
    p.class_name = t.class_name;
    p.p_W_m = {t.p_W.x(), t.p_W.y(), t.p_W.z()};
    const Eigen::SelfAdjointEigenSolver<geometry::Mat3> eig(t.Sigma_p, Eigen::EigenvaluesOnly);
    p.sigma_m = std::sqrt(std::max(0.0, eig.eigenvalues().maxCoeff()));
    p.read_count = t.read_count;
    m.tags.push_back(std::move(p));
  }
  return m;
}

}  // namespace rfgrasp::api::dds
