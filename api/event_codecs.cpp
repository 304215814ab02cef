#include "api/event_codecs.hpp"

#include <nlohmann/json.hpp>

#include "api/codecs.hpp"

namespace rfgrasp::api {

using nlohmann::json;
namespace ev = engine::events;

namespace {

json fields(const ev::TagLocated& e) {
  return {{"epc", e.epc},         {"p_W", toJson(e.p_W)}, {"sigma_m", e.sigma_m},
          {"windows", e.windows}, {"reads", e.reads},     {"read_s", e.read_s},
          {"solve_s", e.solve_s}};
}
json fields(const ev::PlannerStep& e) {
  json regions = json::array();
  for (const auto& r : e.regions) {
    const auto& S = r.Sigma_m2;
    regions.push_back({{"mean_W", toJson(r.mean_W)},
                       {"Sigma_m2", {S(0, 0), S(0, 1), S(0, 2), S(1, 1), S(1, 2), S(2, 2)}},
                       {"contains_tag", r.contains_tag}});
  }
  json path = json::array();
  for (const auto& p : e.camera_path_W) path.push_back(toJson(p));
  return {{"step", e.step},
          {"outcome", e.outcome},
          {"termination", e.termination},
          {"cost", e.cost},
          {"solve_s", e.solve_s},
          {"visible_fraction", e.visible_fraction},
          {"regions", std::move(regions)},
          {"camera_path_W", std::move(path)}};
}
json fields(const ev::PlannerPathCut& e) {
  return {{"step", e.step}, {"waypoints", e.waypoints}, {"kept", e.kept}, {"link", e.link}};
}
json fields(const ev::GraspView& e) {
  return {{"camera_p_W", toJson(e.camera_p_W)}, {"tcp_yaw_rad", e.tcp_yaw_rad}};
}
json fields(const ev::GraspSiteView& e) {
  return {
      {"camera_p_W", toJson(e.camera_p_W)}, {"site_p_W", toJson(e.site_p_W)}, {"off_m", e.off_m}};
}
json fields(const ev::GraspViewUnreachable& e) { return {{"why", e.why}}; }
json fields(const ev::GraspRefused& e) {
  return {{"attempt", e.attempt}, {"why", e.why}, {"decide_s", e.decide_s}};
}
json fields(const ev::GraspAttempt& e) {
  return {{"attempt", e.attempt},   {"p_W", toJson(e.p_W)},     {"yaw_rad", e.yaw_rad},
          {"tilt_rad", e.tilt_rad}, {"pitch_rad", e.pitch_rad}, {"q_value", e.q_value},
          {"decide_s", e.decide_s}};
}
json fields(const ev::GraspSuccess& e) { return {{"epc", e.epc}, {"attempt", e.attempt}}; }
json fields(const ev::GraspFailed& e) { return {{"attempt", e.attempt}, {"why", e.why}}; }
json fields(const ev::GraspedOther& e) { return {{"attempt", e.attempt}}; }
json fields(const ev::LiftedWithOther& e) { return {{"epc", e.epc}, {"attempt", e.attempt}}; }
json fields(const ev::SetAside& e) { return {{"p_W", toJson(e.p_W)}}; }
json fields(const ev::SetAsideFailed& e) { return {{"attempt", e.attempt}, {"why", e.why}}; }
json fields(const ev::PlaceMissed& e) {
  return {{"epc", e.epc}, {"attempt", e.attempt}, {"p_W", toJson(e.p_W)}, {"goal", e.goal}};
}
json fields(const ev::CarryLook& e) {
  return {{"from_p_W", toJson(e.from_p_W)},
          {"to_p_W", toJson(e.to_p_W)},
          {"unknown_cells", e.unknown_cells}};
}
json fields(const ev::Contact& e) {
  return {
      {"fault", e.fault}, {"tcp_p_W", toJson(e.tcp_p_W)}, {"recoveries_left", e.recoveries_left}};
}
json fields(const ev::SortTargets& e) { return {{"count", e.count}}; }
json fields(const ev::InventoryTaken& e) { return {{"tags", e.tags}}; }

}  // namespace

json toJson(const engine::Event& event) {
  return std::visit([](const auto& e) { return fields(e); }, event);
}

}  // namespace rfgrasp::api
