#include "api/dds/messages.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace rfgrasp::api::dds {

namespace {

std::string stringField(const nlohmann::json& data, const char* key) {
  auto it = data.find(key);
  return it != data.end() && it->is_string() ? it->get<std::string>() : std::string();
}

}  // namespace

bool CellStateMsg::sameStateAs(const CellStateMsg& other) const {
  CellStateMsg a = *this;
  a.at = other.at;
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
