#include "daemon/scene_markers.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace rfgrasp::daemon {

namespace {

using api::dds::MarkerMsg;
using geometry::Mat3;
using geometry::Vec3;
using nlohmann::json;

constexpr std::array<float, 4> kInventory{0.55f, 0.36f, 0.96f, 0.35f};  // violet
constexpr std::array<float, 4> kFix{0.96f, 0.62f, 0.04f, 0.45f};        // amber
constexpr std::array<float, 4> kRegion{0.39f, 0.45f, 0.55f, 0.25f};     // slate
constexpr std::array<float, 4> kTagRegion{0.86f, 0.15f, 0.15f, 0.35f};  // red
constexpr std::array<float, 4> kPath{0.49f, 0.23f, 0.93f, 1.0f};        // purple

bool vec3(const json& j, Vec3& out) {
  if (!j.is_array() || j.size() != 3) return false;
  for (const auto& v : j) {
    if (!v.is_number()) return false;
  }
  out = Vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
  return true;
}

}  // namespace

MarkerMsg ellipsoidMarker(const std::string& ns, int id, const Vec3& mean, const Mat3& Sigma,
                          double sigmas, std::array<float, 4> rgba) {
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(0.5 * (Sigma + Sigma.transpose()));
  Mat3 R = eig.eigenvectors();
  if (R.determinant() < 0.0) R.col(2) = -R.col(2);  // a rotation, not a reflection
  const Eigen::Quaterniond q(R);
  MarkerMsg m;
  m.ns = ns;
  m.id = id;
  m.type = MarkerMsg::kSphere;
  m.position = {mean.x(), mean.y(), mean.z()};
  m.orientation_xyzw = {q.x(), q.y(), q.z(), q.w()};
  for (int i = 0; i < 3; ++i) {
    // A sphere marker's scale is its diameter along each axis; 1 mm at least, to stay visible.
    m.scale[static_cast<std::size_t>(i)] =
        std::max(2.0 * sigmas * std::sqrt(std::max(eig.eigenvalues()[i], 0.0)), 1e-3);
  }
  m.color_rgba = rgba;
  return m;
}

bool SceneMarkers::update(const api::EventRecord& e) {
  if (e.type == "task.started") {
    const bool had = !fixes_.empty() || !plan_.empty();
    fixes_.clear();
    plan_.clear();
    return had;
  }
  if (e.type != "task.tag_located" && e.type != "task.planner_step") return false;
  const json d = json::parse(e.data_json, nullptr, /*allow_exceptions=*/false);
  if (!d.is_object()) return false;
  if (e.type == "task.tag_located") {
    Vec3 p;
    if (!d.contains("epc") || !d["epc"].is_string() || !vec3(d.value("p_W", json()), p)) {
      return false;
    }
    const double sigma = d.value("sigma_m", 0.0);
    const auto epc = d["epc"].get<std::string>();
    MarkerMsg m = ellipsoidMarker("tag_fixes", static_cast<int>(fixes_.size()), p,
                                  Mat3::Identity() * sigma * sigma, 3.0, kFix);
    if (auto it = fixes_.find(epc); it != fixes_.end()) m.id = it->second.id;
    m.text = epc;
    fixes_[epc] = m;
    return true;
  }
  plan_.clear();
  int id = 0;
  for (const auto& r : d.value("regions", json::array())) {
    Vec3 mean;
    const json s = r.value("Sigma_m2", json());
    if (!vec3(r.value("mean_W", json()), mean) || !s.is_array() || s.size() != 6) continue;
    Mat3 S;
    S << s[0].get<double>(), s[1].get<double>(), s[2].get<double>(), s[1].get<double>(),
        s[3].get<double>(), s[4].get<double>(), s[2].get<double>(), s[4].get<double>(),
        s[5].get<double>();
    const bool tag = r.value("contains_tag", false);
    plan_.push_back(
        ellipsoidMarker("occluded_regions", id++, mean, S, 2.0, tag ? kTagRegion : kRegion));
  }
  MarkerMsg path;
  path.ns = "camera_path";
  path.type = MarkerMsg::kLineStrip;
  path.scale = {0.006, 0.0, 0.0};  // a line strip's width
  path.color_rgba = kPath;
  for (const auto& p : d.value("camera_path_W", json::array())) {
    Vec3 v;
    if (vec3(p, v)) path.points.push_back({v.x(), v.y(), v.z()});
  }
  if (path.points.size() >= 2) plan_.push_back(std::move(path));
  return true;
}

void SceneMarkers::setTags(const std::vector<engine::InventoryEntry>& tags) {
  inventory_.clear();
  for (const auto& t : tags) {
    MarkerMsg m = ellipsoidMarker("inventory", static_cast<int>(inventory_.size()), t.p_W,
                                  t.Sigma_p, 3.0, kInventory);
    m.text = t.epc_hex;
    inventory_.push_back(std::move(m));
  }
}

std::vector<MarkerMsg> SceneMarkers::markers(api::dds::RosTime stamp) const {
  std::vector<MarkerMsg> out;
  MarkerMsg clear;
  clear.action = MarkerMsg::kDeleteAll;
  out.push_back(clear);
  for (const auto& m : inventory_) out.push_back(m);
  for (const auto& [epc, m] : fixes_) out.push_back(m);
  for (const auto& m : plan_) out.push_back(m);
  for (auto& m : out) m.stamp = stamp;
  return out;
}

}  // namespace rfgrasp::daemon
