#include "daemon/robot_state_topics.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <string>

namespace rfgrasp::daemon {

namespace {

using api::dds::RosTime;
using api::dds::TransformMsg;

// The UR chain's links as its ROS 2 description names them; a model without one skips it.
constexpr const char* kChain[] = {"base_link",    "shoulder_link", "upper_arm_link", "forearm_link",
                                  "wrist_1_link", "wrist_2_link",  "wrist_3_link",   "tool0"};

TransformMsg transform(RosTime stamp, const std::string& parent, const std::string& child,
                       const geometry::Pose& T_P_C) {
  const Eigen::Quaterniond q(T_P_C.linear());
  const geometry::Vec3& t = T_P_C.translation();
  return {stamp, parent, child, {t.x(), t.y(), t.z()}, {q.x(), q.y(), q.z(), q.w()}};
}

}  // namespace

std::vector<TransformMsg> staticTransforms(const robot::RobotModel& robot, RosTime stamp) {
  return {transform(stamp, kWorldFrame, "base_link", robot.basePose()),
          transform(stamp, "tool0", "tcp", robot.flangeToTcp()),
          transform(stamp, "tool0", kCameraFrame, robot.flangeToCamera())};
}

RobotStateSample robotState(const robot::RobotModel& robot, const std::vector<double>& q_rad,
                            RosTime stamp) {
  RobotStateSample out;
  out.joints.stamp = stamp;
  const auto& names = robot.jointNames();
  const std::size_t n = std::min(names.size(), q_rad.size());
  out.joints.name.assign(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(n));
  out.joints.position.assign(q_rad.begin(), q_rad.begin() + static_cast<std::ptrdiff_t>(n));
  if (q_rad.size() != static_cast<std::size_t>(kArmDof)) return out;  // no pose to give
  JointVector q;
  for (int i = 0; i < kArmDof; ++i) q[i] = q_rad[static_cast<std::size_t>(i)];
  std::string parent;
  geometry::Pose T_W_parent = geometry::Pose::Identity();
  for (const char* link : kChain) {
    auto T_W_link = robot.linkPose(q, link);
    if (!T_W_link) continue;
    if (!parent.empty()) {
      out.transforms.push_back(transform(stamp, parent, link, T_W_parent.inverse() * *T_W_link));
    }
    parent = link;
    T_W_parent = *T_W_link;
  }
  return out;
}

}  // namespace rfgrasp::daemon
