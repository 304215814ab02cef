// rt/joint_states, rt/tf and rt/tf_static with the ROS 2 standard types (drivers/ros_msgs).
#include "api/dds/robot_state.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "api/dds/participant.hpp"
#include "sensor_msgs/msg/JointStatePubSubTypes.h"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"

namespace rfgrasp::api::dds {

namespace fdds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

namespace {

builtin_interfaces::msg::Time toIdl(const RosTime& t) {
  builtin_interfaces::msg::Time s;
  s.sec(t.sec);
  s.nanosec(t.nanosec);
  return s;
}

RosTime fromIdl(const builtin_interfaces::msg::Time& s) { return {s.sec(), s.nanosec()}; }

sensor_msgs::msg::JointState toIdl(const JointStateMsg& m) {
  sensor_msgs::msg::JointState s;
  s.header().stamp(toIdl(m.stamp));
  s.header().frame_id(m.frame_id);
  s.name(m.name);
  s.position(m.position);
  s.velocity(m.velocity);
  s.effort(m.effort);
  return s;
}

JointStateMsg fromIdl(const sensor_msgs::msg::JointState& s) {
  return {fromIdl(s.header().stamp()),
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
    x.header().stamp(toIdl(t.stamp));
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
    out.push_back({fromIdl(x.header().stamp()),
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
  ParticipantPtr participant;
  fdds::DataWriter* joints = nullptr;
  fdds::DataWriter* tf = nullptr;
  fdds::DataWriter* tf_static = nullptr;
};

RobotStatePublisher::RobotStatePublisher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RobotStatePublisher::~RobotStatePublisher() = default;

Expected<std::unique_ptr<RobotStatePublisher>> RobotStatePublisher::create(const BusOptions& o) {
  auto participant = createParticipant(o);
  if (!participant) return std::unexpected(participant.error());
  auto impl = std::make_unique<Impl>();
  impl->participant = std::move(*participant);
  fdds::DomainParticipant& p = *impl->participant;
  fdds::Publisher* pub = p.create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  if (pub == nullptr) return fail(ErrorCode::kInternal, "could not create a DDS publisher");
  auto makeWriter = [&](const char* name, fdds::TopicDataType* type,
                        fdds::DataWriter*& out) -> Expected<void> {
    auto topic = createTopic(p, name, type);
    if (!topic) return std::unexpected(topic.error());
    fdds::DataWriterQos q = pub->get_default_datawriter_qos();
    applyRosQos(q, name);
    out = pub->create_datawriter(*topic, q);
    if (out == nullptr) {
      return fail(ErrorCode::kInternal, fmt::format("could not create a DDS writer on {}", name));
    }
    return {};
  };
  if (auto ok =
          makeWriter(kJointStatesTopic, new sensor_msgs::msg::JointStatePubSubType(), impl->joints);
      !ok) {
    return std::unexpected(ok.error());
  }
  // Both tf topics carry one type, registered once.
  if (auto ok = makeWriter(kTfTopic, new tf2_msgs::msg::TFMessagePubSubType(), impl->tf); !ok) {
    return std::unexpected(ok.error());
  }
  if (auto ok =
          makeWriter(kTfStaticTopic, new tf2_msgs::msg::TFMessagePubSubType(), impl->tf_static);
      !ok) {
    return std::unexpected(ok.error());
  }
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
  fdds::DataWriter* w = std::strcmp(topic, kJointStatesTopic) == 0 ? impl_->joints
                        : std::strcmp(topic, kTfTopic) == 0        ? impl_->tf
                        : std::strcmp(topic, kTfStaticTopic) == 0  ? impl_->tf_static
                                                                   : nullptr;
  fdds::PublicationMatchedStatus s;
  if (w == nullptr || w->get_publication_matched_status(s) != ReturnCode::RETCODE_OK) return 0;
  return s.current_count;
}

class RobotStateSubscriber::Impl {
 public:
  ~Impl() { participant.reset(); }  // the readers go before their listeners
  ParticipantPtr participant;
  std::vector<std::unique_ptr<fdds::DataReaderListener>> listeners;
  std::vector<std::pair<std::string, fdds::DataReader*>> readers;
};

RobotStateSubscriber::RobotStateSubscriber(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RobotStateSubscriber::~RobotStateSubscriber() = default;

Expected<std::unique_ptr<RobotStateSubscriber>> RobotStateSubscriber::create(
    const BusOptions& o, RobotStateCallbacks cb) {
  auto participant = createParticipant(o);
  if (!participant) return std::unexpected(participant.error());
  auto impl = std::make_unique<Impl>();
  impl->participant = std::move(*participant);
  fdds::DomainParticipant& p = *impl->participant;
  fdds::Subscriber* sub = p.create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (sub == nullptr) return fail(ErrorCode::kInternal, "could not create a DDS subscriber");
  auto makeReader = [&](const char* name, fdds::TopicDataType* type,
                        std::unique_ptr<fdds::DataReaderListener> listener) -> Expected<void> {
    auto topic = createTopic(p, name, type);
    if (!topic) return std::unexpected(topic.error());
    fdds::DataReaderQos q = sub->get_default_datareader_qos();
    applyRosQos(q, name);
    fdds::DataReader* r = sub->create_datareader(*topic, q, listener.get());
    if (r == nullptr) {
      return fail(ErrorCode::kInternal, fmt::format("could not create a DDS reader on {}", name));
    }
    impl->listeners.push_back(std::move(listener));
    impl->readers.emplace_back(name, r);
    return {};
  };
  if (cb.on_joints) {
    auto fn = [f = cb.on_joints](const sensor_msgs::msg::JointState& s) { f(fromIdl(s)); };
    auto ok = makeReader(kJointStatesTopic, new sensor_msgs::msg::JointStatePubSubType(),
                         takeListener<sensor_msgs::msg::JointState>(fn));
    if (!ok) return std::unexpected(ok.error());
  }
  if (cb.on_transforms) {
    for (const bool fixed : {false, true}) {
      auto fn = [f = cb.on_transforms, fixed](const tf2_msgs::msg::TFMessage& s) {
        f(fromIdl(s), fixed);
      };
      auto ok =
          makeReader(fixed ? kTfStaticTopic : kTfTopic, new tf2_msgs::msg::TFMessagePubSubType(),
                     takeListener<tf2_msgs::msg::TFMessage>(fn));
      if (!ok) return std::unexpected(ok.error());
    }
  }
  return std::unique_ptr<RobotStateSubscriber>(new RobotStateSubscriber(std::move(impl)));
}

int RobotStateSubscriber::matchedWriters(const char* topic) const {
  for (const auto& [name, r] : impl_->readers) {
    if (name != topic) continue;
    fdds::SubscriptionMatchedStatus s;
    if (r->get_subscription_matched_status(s) != ReturnCode::RETCODE_OK) return 0;
    return s.current_count;
  }
  return 0;
}

}  // namespace rfgrasp::api::dds
