#pragma once
// What the engine reports while a task runs, one struct per event type: plain values with their
// units and frames in their names. The daemon streams them as `task.<type>` (their JSON lives in
// api/codecs, their schemas in api/openapi.yaml); the bench logs them. No transport here.

#include <string>
#include <variant>
#include <vector>

#include "core/geometry/pose.hpp"

namespace rfgrasp::engine::events {

using geometry::Vec3;

/// The target located (again after every attempt, and each placed tag after its drop).
struct TagLocated {
  static constexpr const char* kType = "tag_located";
  std::string epc;
  Vec3 p_W = Vec3::Zero();
  double sigma_m = 0.0;  ///< rms of the fix's standard deviations
  int windows = 0;       ///< read windows the fix took
  int reads = 0;
  double read_s = 0.0;   ///< reader time the fix took
  double solve_s = 0.0;  ///< wall time the localizer took
};

/// One occluded region of the map as the planner saw it: a Gaussian (paper §IV-A).
struct OccludedRegion {
  Vec3 mean_W = Vec3::Zero();
  geometry::Mat3 Sigma_m2 = geometry::Mat3::Identity();
  bool contains_tag = false;  ///< the RFID location lies in it (region 1 of the paper)
};

/// One replan of the exploration (RF-visual servoing).
struct PlannerStep {
  static constexpr const char* kType = "planner_step";
  int step = 0;
  std::string outcome;      ///< plugin::toString(PlanOutcome)
  std::string termination;  ///< plugin::toString(Termination)
  double cost = 0.0;
  double solve_s = 0.0;
  double visible_fraction = 0.0;        ///< of the tag's region the camera sees
  std::vector<OccludedRegion> regions;  ///< what the plan was made against
  std::vector<Vec3> camera_path_W;      ///< the camera's position at each waypoint of the plan
};

/// A link of the arm would meet what the map holds on the way to a waypoint of the planner's
/// path: the path is followed only up to the waypoint before.
struct PlannerPathCut {
  static constexpr const char* kType = "planner_path_cut";
  int step = 0;
  int waypoints = 0;
  int kept = 0;
  std::string link;
};

/// The camera looks straight down on the target before a grasp decision.
struct GraspView {
  static constexpr const char* kType = "grasp_view";
  Vec3 camera_p_W = Vec3::Zero();
  double tcp_yaw_rad = 0.0;
};

/// The policy's grasp lies far off the grasp view: the camera looks down on its site too and
/// the policy decides again from both.
struct GraspSiteView {
  static constexpr const char* kType = "grasp_site_view";
  Vec3 camera_p_W = Vec3::Zero();
  Vec3 site_p_W = Vec3::Zero();
  double off_m = 0.0;
};

/// No grasp view in reach: the decision uses the current one.
struct GraspViewUnreachable {
  static constexpr const char* kType = "grasp_view_unreachable";
  std::string why;
};

/// The grasp policy found no safe grasp from this view: an attempt, and the task explores again.
struct GraspRefused {
  static constexpr const char* kType = "grasp_refused";
  int attempt = 0;
  std::string why;
  double decide_s = 0.0;  ///< wall time of the policy's decide() calls
};

/// A grasp about to be executed: the tcp at p_W, turned yaw_rad about the vertical, the tool
/// leaning tilt_rad about the closing direction and pitch_rad about the axis across it.
struct GraspAttempt {
  static constexpr const char* kType = "grasp_attempt";
  int attempt = 0;
  Vec3 p_W = Vec3::Zero();
  double yaw_rad = 0.0;
  double tilt_rad = 0.0;
  double pitch_rad = 0.0;
  double q_value = 0.0;
  double decide_s = 0.0;  ///< wall time of the policy's decide() calls for it
};

/// RF verified that a wanted tag rose between the fingers.
struct GraspSuccess {
  static constexpr const char* kType = "grasp_success";
  std::string epc;
  int attempt = 0;
};

/// The grasp lifted nothing (why).
struct GraspFailed {
  static constexpr const char* kType = "grasp_failed";
  int attempt = 0;
  std::string why;
};

/// Something without a wanted tag came up: it is set aside.
struct GraspedOther {
  static constexpr const char* kType = "grasped_other";
  int attempt = 0;
};

/// A wanted tag rose with the gripper but not between the fingers (in or under what was
/// grasped): that is put back, and the grasp is not tried again.
struct LiftedWithOther {
  static constexpr const char* kType = "lifted_with_other";
  std::string epc;
  int attempt = 0;
};

/// Where what came up by mistake was let go.
struct SetAside {
  static constexpr const char* kType = "set_aside";
  Vec3 p_W = Vec3::Zero();
};

/// What came up by mistake cannot be carried anywhere in reach: it is put back.
struct SetAsideFailed {
  static constexpr const char* kType = "set_aside_failed";
  int attempt = 0;
  std::string why;
};

/// A placed tag is not found where it was put (`goal`): the task searches for it again.
struct PlaceMissed {
  static constexpr const char* kType = "place_missed";
  std::string epc;
  int attempt = 0;
  Vec3 p_W = Vec3::Zero();
  std::string goal;
};

/// Part of the way to where the held item goes is unknown and the crossing it needs is out of
/// reach: the camera looks along the way first.
struct CarryLook {
  static constexpr const char* kType = "carry_look";
  Vec3 from_p_W = Vec3::Zero();
  Vec3 to_p_W = Vec3::Zero();
  int unknown_cells = 0;
};

/// A protective stop the arm backed out of, the way it came; the task goes on.
struct Contact {
  static constexpr const char* kType = "contact";
  std::string fault;
  Vec3 tcp_p_W = Vec3::Zero();
  int recoveries_left = 0;
};

/// A sort found this many tags of its class.
struct SortTargets {
  static constexpr const char* kType = "sort_targets";
  int count = 0;
};

/// An inventory located this many tags.
struct InventoryTaken {
  static constexpr const char* kType = "inventory";
  int tags = 0;
};

}  // namespace rfgrasp::engine::events

namespace rfgrasp::engine {

/// Every event the engine reports (TaskObserver::onEvent).
using Event =
    std::variant<events::TagLocated, events::PlannerStep, events::PlannerPathCut, events::GraspView,
                 events::GraspSiteView, events::GraspViewUnreachable, events::GraspRefused,
                 events::GraspAttempt, events::GraspSuccess, events::GraspFailed,
                 events::GraspedOther, events::LiftedWithOther, events::SetAside,
                 events::SetAsideFailed, events::PlaceMissed, events::CarryLook, events::Contact,
                 events::SortTargets, events::InventoryTaken>;

/// The event's type name ("grasp_attempt"); streamed as "task.<type>".
inline const char* eventType(const Event& event) {
  return std::visit([](const auto& e) { return std::decay_t<decltype(e)>::kType; }, event);
}

}  // namespace rfgrasp::engine
