#pragma once
// The arm as ROS 2's robot_state_publisher would put it on rt/joint_states, rt/tf and
// rt/tf_static (api/dds/robot_state.hpp), from the robot model and a joint state: the joints by
// their URDF names, the chain from base_link to tool0 link by link, and what never moves
// (world -> base_link, tool0 -> tcp and the camera's optical frame) as static transforms.

#include <vector>

#include "api/dds/robot_state.hpp"
#include "core/robot/robot_model.hpp"

namespace rfgrasp::daemon {

/// The world frame's name on tf (the cell's frame W).
inline constexpr const char* kWorldFrame = "world";
/// The camera's optical frame on tf (z forward, x right, y down), which its images are in.
inline constexpr const char* kCameraFrame = "camera_color_optical_frame";

/// world -> base_link, tool0 -> tcp, tool0 -> camera_color_optical_frame.
std::vector<api::dds::TransformMsg> staticTransforms(const robot::RobotModel& robot,
                                                     api::dds::RosTime stamp);

/// The joints by name, and each chain link in its parent's frame for joint state `q`.
struct RobotStateSample {
  api::dds::JointStateMsg joints;
  std::vector<api::dds::TransformMsg> transforms;
};
RobotStateSample robotState(const robot::RobotModel& robot, const std::vector<double>& q_rad,
                            api::dds::RosTime stamp);

}  // namespace rfgrasp::daemon
