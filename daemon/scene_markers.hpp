#pragma once
// What the engine knows, as RViz markers (api/dds/markers.hpp), kept up to date from the events
// it reports: the inventory's tags (3-sigma ellipsoids of their covariance), the running task's
// tag fixes (3-sigma spheres of their rms sigma), the occluded regions the planner last planned
// against (2-sigma ellipsoids; the tag's red) and the camera's planned path (a line strip). A
// new task clears what the previous one left.

#include <map>
#include <string>
#include <vector>

#include "api/dds/markers.hpp"
#include "api/model.hpp"
#include "core/engine/task.hpp"

namespace rfgrasp::daemon {

class SceneMarkers {
 public:
  /// Takes one journaled event; true when the picture changed.
  bool update(const api::EventRecord& event);
  /// The last inventory's tags.
  void setTags(const std::vector<engine::InventoryEntry>& tags);
  /// A DELETEALL, then every marker (what a MarkerArray on a keep-last-1 topic should hold).
  [[nodiscard]] std::vector<api::dds::MarkerMsg> markers(api::dds::RosTime stamp) const;

 private:
  std::vector<api::dds::MarkerMsg> inventory_;
  std::map<std::string, api::dds::MarkerMsg> fixes_;  // by EPC
  std::vector<api::dds::MarkerMsg> plan_;             // regions and the camera path
};

/// An ellipsoid marker `sigmas` standard deviations out of covariance `Sigma` (m^2) at `mean`.
api::dds::MarkerMsg ellipsoidMarker(const std::string& ns, int id, const geometry::Vec3& mean,
                                    const geometry::Mat3& Sigma, double sigmas,
                                    std::array<float, 4> rgba);

}  // namespace rfgrasp::daemon
