#pragma once
// Relays the daemon onto DDS (api/dds): every event of the task service's stream goes to
// rt/rfgrasp/task_events, the cell's state to rt/rfgrasp/cell_state when it changes and every
// period, and the last successful inventory to rt/rfgrasp/tags. With the robot model, the arm
// goes to ROS 2's rt/joint_states, rt/tf and rt/tf_static as well (robot_state_topics.hpp),
// every joint_state_period_s; the camera's frames to its image topics; and what the engine
// knows (tags, fixes, occluded regions, the planned path) as RViz markers on rt/rfgrasp/markers
// (scene_markers.hpp). The bridge writes from a thread of its own, so a task's progress never
// waits on DDS.

#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "api/dds/messages.hpp"
#include "api/service.hpp"
#include "core/common/error.hpp"
#include "core/config/cell_config.hpp"
#include "core/hw/types.hpp"
#include "core/robot/robot_model.hpp"
#include "daemon/scene_markers.hpp"

namespace rfgrasp::api::dds {
class CameraPublisher;
class MarkerPublisher;
class Publisher;
class RobotStatePublisher;
}  // namespace rfgrasp::api::dds

namespace rfgrasp::daemon {

class DdsBridge {
 public:
  /// Starts DDS as `config` says (domain, cell id, loopback only) and subscribes to the
  /// service's events; with `robot`, publishes the arm on the ROS 2 topics too. Fails, saying
  /// why, when a publisher cannot be created.
  static Expected<std::unique_ptr<DdsBridge>> start(
      api::Service& service, const config::DdsConfig& config,
      std::shared_ptr<const robot::RobotModel> robot = nullptr);
  /// Stops: publishes what is still queued and a last cell state, waits (bounded) for
  /// reliable readers to acknowledge, then leaves the domain.
  ~DdsBridge();
  DdsBridge(const DdsBridge&) = delete;
  DdsBridge& operator=(const DdsBridge&) = delete;

  /// Events handed to DDS since start (for logs and tests).
  [[nodiscard]] long published() const;

  /// A frame the engine captured: the newest is published on the camera topics
  /// (api/dds/camera_topics.hpp) from the bridge's thread; older unpublished ones are dropped.
  void onFrame(const hw::RgbdFrame& frame);

 private:
  DdsBridge(api::Service& service, const config::DdsConfig& config,
            std::unique_ptr<api::dds::Publisher> publisher,
            std::shared_ptr<const robot::RobotModel> robot,
            std::unique_ptr<api::dds::RobotStatePublisher> robot_publisher,
            std::unique_ptr<api::dds::CameraPublisher> camera_publisher,
            std::unique_ptr<api::dds::MarkerPublisher> marker_publisher);
  void loop();
  void publishFrame(const hw::RgbdFrame& frame);
  void publishMarkers();
  void publishCellState(bool only_if_changed);
  void publishRobotState();
  void publishInventory(const std::string& task_id);

  api::Service& service_;
  const std::string cell_id_;
  const double period_s_;
  std::unique_ptr<api::dds::Publisher> publisher_;
  const double joint_period_s_;
  std::shared_ptr<const robot::RobotModel> robot_;
  std::unique_ptr<api::dds::RobotStatePublisher> robot_publisher_;
  std::unique_ptr<api::dds::CameraPublisher> camera_publisher_;
  std::unique_ptr<api::dds::MarkerPublisher> marker_publisher_;
  SceneMarkers scene_;  // the bridge thread's only
  std::unique_ptr<api::Subscription> subscription_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<api::EventRecord> queue_;
  bool stopping_ = false;
  bool static_published_ = false;       // the bridge thread's only
  std::optional<hw::RgbdFrame> frame_;  // the newest captured frame not yet published
  long dropped_ = 0;
  long published_ = 0;
  std::thread thread_;

  std::optional<api::dds::CellStateMsg> last_state_;  ///< the bridge's thread's only
};

}  // namespace rfgrasp::daemon
