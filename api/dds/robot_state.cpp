// rt/joint_states, rt/tf and rt/tf_static with the ROS 2 standard types (drivers/ros_msgs).
#include "api/dds/robot_state.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstring>

#include "api/dds/participant.hpp"
#include "sensor_msgs/msg/JointStatePubSubTypes.h"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"

namespace rfgrasp::api::dds {

namespace fdds = eprosima::fastdds::dds;

namespace {

sensor_msgs::msg::JointState toIdl(const JointStateMsg& m) {
  sensor_msgs::msg::JointState s;
  s.header().stamp(timeToIdl(m.stamp));
  s.header().frame_id(m.frame_id);
  s.name(m.name);
  s.position(m.position);
  s.velocity(m.velocity);
  s.effort(m.effort);
  return s;
}

JointStateMsg fromIdl(const sensor_msgs::msg::JointState& s) {
  return {timeFromIdl(s.header().stamp()),
          s.header().frame_id(),
          s.name(),
          s.position(),
          s.velocity(),
          s.effort()};
}

tf2_msgs::msg::TFMessage toIdl(const std::vector<TransformMsg>& ts) {
  tf2_msgs::msg::TFMessage s;
  for (const auto& t : ts) {
    geometry_msgs::msg::TransformStamped x;
    x.header().stamp(timeToIdl(t.stamp));
    x.header().frame_id(t.parent_frame);
    x.child_frame_id(t.child_frame);
    x.transform().translation().x(t.translation_m[0]);
    x.transform().translation().y(t.translation_m[1]);
    x.transform().translation().z(t.translation_m[2]);
    x.transform().rotation().x(t.rotation_xyzw[0]);
    x.transform().rotation().y(t.rotation_xyzw[1]);
    x.transform().rotation().z(t.rotation_xyzw[2]);
    x.transform().rotation().w(t.rotation_xyzw[3]);
    s.transforms().push_back(std::move(x));
  }
  return s;
}

std::vector<TransformMsg> fromIdl(const tf2_msgs::msg::TFMessage& s) {
  std::vector<TransformMsg> out;
  for (const auto& x : s.transforms()) {
    const auto& tr = x.transform().translation();
    const auto& q = x.transform().rotation();
    out.push_back({timeFromIdl(x.header().stamp()),
                   x.header().frame_id(),
                   x.child_frame_id(),
                   {tr.x(), tr.y(), tr.z()},
                   {q.x(), q.y(), q.z(), q.w()}});
  }
  return out;
}

// tf2 and the joint state broadcaster's QoS: reliable; the static transforms transient local.
template <typename Q>
void applyRosQos(Q& q, const char* topic) {
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  const bool fixed = std::strcmp(topic, kTfStaticTopic) == 0;
  q.durability().kind =
      fixed ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  q.history().depth = fixed ? 1 : std::strcmp(topic, kTfTopic) == 0 ? 100 : 10;
}

}  // namespace

class RobotStatePublisher::Impl {
 public:
  std::unique_ptr<WriterSet> set;
  fdds::DataWriter* joints = nullptr;
  fdds::DataWriter* tf = nullptr;
  fdds::DataWriter* tf_static = nullptr;
};

RobotStatePublisher::RobotStatePublisher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RobotStatePublisher::~RobotStatePublisher() = default;

Expected<std::unique_ptr<RobotStatePublisher>> RobotStatePublisher::create(const BusOptions& o) {
  auto set = WriterSet::create(o);
  if (!set) return std::unexpected(set.error());
  auto impl = std::make_unique<Impl>();
  impl->set = std::move(*set);
  const auto add = [&](const char* topic, fdds::TopicDataType* type) {
    return impl->set->add(topic, type, [topic](fdds::DataWriterQos& q) { applyRosQos(q, topic); });
  };
  auto joints = add(kJointStatesTopic, new sensor_msgs::msg::JointStatePubSubType());
  if (!joints) return std::unexpected(joints.error());
  auto tf = add(kTfTopic, new tf2_msgs::msg::TFMessagePubSubType());
  if (!tf) return std::unexpected(tf.error());
  auto tf_static = add(kTfStaticTopic, new tf2_msgs::msg::TFMessagePubSubType());
  if (!tf_static) return std::unexpected(tf_static.error());
  impl->joints = *joints;
  impl->tf = *tf;
  impl->tf_static = *tf_static;
  return std::unique_ptr<RobotStatePublisher>(new RobotStatePublisher(std::move(impl)));
}

Expected<void> RobotStatePublisher::publishJoints(const JointStateMsg& m) {
  auto sample = toIdl(m);
  if (!impl_->joints->write(&sample)) {
    return fail(ErrorCode::kUnavailable, fmt::format("DDS write on {} failed", kJointStatesTopic));
  }
  return {};
}

Expected<void> RobotStatePublisher::publishTransforms(const std::vector<TransformMsg>& ts,
                                                      bool fixed) {
  auto sample = toIdl(ts);
  if (!(fixed ? impl_->tf_static : impl_->tf)->write(&sample)) {
    return fail(ErrorCode::kUnavailable,
                fmt::format("DDS write on {} failed", fixed ? kTfStaticTopic : kTfTopic));
  }
  return {};
}

int RobotStatePublisher::matchedReaders(const char* topic) const {
  return impl_->set->matched(topic);
}

class RobotStateSubscriber::Impl {
 public:
  std::unique_ptr<ReaderSet> set;
};

RobotStateSubscriber::RobotStateSubscriber(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RobotStateSubscriber::~RobotStateSubscriber() = default;

Expected<std::unique_ptr<RobotStateSubscriber>> RobotStateSubscriber::create(
    const BusOptions& o, RobotStateCallbacks cb) {
  auto set = ReaderSet::create(o);
  if (!set) return std::unexpected(set.error());
  auto impl = std::make_unique<Impl>();
  impl->set = std::move(*set);
  const auto qos = [](const char* topic) {
    return [topic](fdds::DataReaderQos& q) { applyRosQos(q, topic); };
  };
  if (cb.on_joints) {
    auto fn = [f = cb.on_joints](const sensor_msgs::msg::JointState& s) { f(fromIdl(s)); };
    auto ok =
        impl->set->add(kJointStatesTopic, new sensor_msgs::msg::JointStatePubSubType(),
                       qos(kJointStatesTopic), takeListener<sensor_msgs::msg::JointState>(fn));
    if (!ok) return std::unexpected(ok.error());
  }
  if (cb.on_transforms) {
    for (const bool fixed : {false, true}) {
      auto fn = [f = cb.on_transforms, fixed](const tf2_msgs::msg::TFMessage& s) {
        f(fromIdl(s), fixed);
      };
      const char* topic = fixed ? kTfStaticTopic : kTfTopic;
      auto ok = impl->set->add(topic, new tf2_msgs::msg::TFMessagePubSubType(), qos(topic),
                               takeListener<tf2_msgs::msg::TFMessage>(fn));
      if (!ok) return std::unexpected(ok.error());
    }
  }
  return std::unique_ptr<RobotStateSubscriber>(new RobotStateSubscriber(std::move(impl)));
}

int RobotStateSubscriber::matchedWriters(const char* topic) const {
  return impl_->set->matched(topic);
}

}  // namespace rfgrasp::api::dds
