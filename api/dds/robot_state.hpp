#pragma once
// The arm on the ROS 2 standard topics, as ROS 2's joint state broadcaster and
// robot_state_publisher put it, so that RViz or Foxglove on the same domain show the cell:
//   rt/joint_states  sensor_msgs::msg::dds_::JointState_  reliable, volatile, keep last 10
//   rt/tf            tf2_msgs::msg::dds_::TFMessage_      reliable, volatile, keep last 100
//   rt/tf_static     tf2_msgs::msg::dds_::TFMessage_      reliable, transient local, keep last 1
// (tf2's QoS: a late joiner gets the static transforms, the moving ones come at the rate the
// daemon samples the cell). Plain structs here; Fast DDS stays in robot_state.cpp.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "api/dds/bus.hpp"
#include "core/common/error.hpp"

namespace rfgrasp::api::dds {

inline constexpr const char* kJointStatesTopic = "rt/joint_states";
inline constexpr const char* kTfTopic = "rt/tf";
inline constexpr const char* kTfStaticTopic = "rt/tf_static";

/// sensor_msgs/msg/JointState.
struct JointStateMsg {
  RosTime stamp;
  std::string frame_id;
  std::vector<std::string> name;
  std::vector<double> position, velocity, effort;
  bool operator==(const JointStateMsg&) const = default;
};

/// geometry_msgs/msg/TransformStamped: the child frame's pose in the parent's.
struct TransformMsg {
  RosTime stamp;
  std::string parent_frame, child_frame;
  std::array<double, 3> translation_m{0.0, 0.0, 0.0};
  std::array<double, 4> rotation_xyzw{0.0, 0.0, 0.0, 1.0};
  bool operator==(const TransformMsg&) const = default;
};

/// Writes the three topics from a participant of its own. Thread-safe.
class RobotStatePublisher {
 public:
  static Expected<std::unique_ptr<RobotStatePublisher>> create(const BusOptions& options);
  ~RobotStatePublisher();
  RobotStatePublisher(const RobotStatePublisher&) = delete;
  RobotStatePublisher& operator=(const RobotStatePublisher&) = delete;

  Expected<void> publishJoints(const JointStateMsg& joints);
  /// One TFMessage on rt/tf, or on rt/tf_static when `fixed`.
  Expected<void> publishTransforms(const std::vector<TransformMsg>& transforms, bool fixed);
  [[nodiscard]] int matchedReaders(const char* topic) const;

 private:
  class Impl;
  explicit RobotStatePublisher(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

struct RobotStateCallbacks {
  std::function<void(const JointStateMsg&)> on_joints;
  /// A TFMessage's transforms, with `fixed` true for rt/tf_static.
  std::function<void(const std::vector<TransformMsg>&, bool fixed)> on_transforms;
};

/// Reads the three topics with ROS 2's QoS for them (tests, tools).
class RobotStateSubscriber {
 public:
  static Expected<std::unique_ptr<RobotStateSubscriber>> create(const BusOptions& options,
                                                                RobotStateCallbacks callbacks);
  ~RobotStateSubscriber();
  RobotStateSubscriber(const RobotStateSubscriber&) = delete;
  RobotStateSubscriber& operator=(const RobotStateSubscriber&) = delete;
  [[nodiscard]] int matchedWriters(const char* topic) const;

 private:
  class Impl;
  explicit RobotStateSubscriber(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rfgrasp::api::dds
