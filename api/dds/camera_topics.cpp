// The camera topics with the ROS 2 standard types (drivers/ros_msgs).
#include "api/dds/camera_topics.hpp"

#include <fmt/format.h>

#include <cstring>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "api/dds/participant.hpp"
#include "sensor_msgs/msg/CameraInfoPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"

namespace rfgrasp::api::dds {

namespace fdds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

namespace {

std_msgs::msg::Header header(const RosTime& t, const std::string& frame) {
  std_msgs::msg::Header h;
  h.stamp().sec(t.sec);
  h.stamp().nanosec(t.nanosec);
  h.frame_id(frame);
  return h;
}

RosTime stampOf(const std_msgs::msg::Header& h) { return {h.stamp().sec(), h.stamp().nanosec()}; }

sensor_msgs::msg::Image toIdl(const ImageMsg& m) {
  sensor_msgs::msg::Image s;
  s.header(header(m.stamp, m.frame_id));
  s.height(m.height);
  s.width(m.width);
  s.encoding(m.encoding);
  s.is_bigendian(m.is_bigendian);
  s.step(m.step);
  s.data(m.data);
  return s;
}

ImageMsg fromIdl(const sensor_msgs::msg::Image& s) {
  return {stampOf(s.header()), s.header().frame_id(), s.height(), s.width(),
          s.encoding(),        s.is_bigendian(),      s.step(),   s.data()};
}

sensor_msgs::msg::CameraInfo toIdl(const CameraInfoMsg& m) {
  sensor_msgs::msg::CameraInfo s;
  s.header(header(m.stamp, m.frame_id));
  s.height(m.height);
  s.width(m.width);
  s.distortion_model(m.distortion_model);
  s.d(m.d);
  s.k(m.k);
  s.r(m.r);
  s.p(m.p);
  s.binning_x(0);
  s.binning_y(0);
  return s;
}

CameraInfoMsg fromIdl(const sensor_msgs::msg::CameraInfo& s) {
  return {stampOf(s.header()),
          s.header().frame_id(),
          s.height(),
          s.width(),
          s.distortion_model(),
          s.d(),
          s.k(),
          s.r(),
          s.p()};
}

// ROS 2's sensor data QoS (rmw_qos_profile_sensor_data): best effort, volatile, keep last.
template <typename Q>
void applySensorQos(Q& q) {
  q.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
}

}  // namespace

class CameraPublisher::Impl {
 public:
  ParticipantPtr participant;
  fdds::DataWriter* color = nullptr;
  fdds::DataWriter* info = nullptr;
  fdds::DataWriter* depth = nullptr;
};

CameraPublisher::CameraPublisher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CameraPublisher::~CameraPublisher() = default;

Expected<std::unique_ptr<CameraPublisher>> CameraPublisher::create(const BusOptions& o) {
  auto participant = createParticipant(o);
  if (!participant) return std::unexpected(participant.error());
  auto impl = std::make_unique<Impl>();
  impl->participant = std::move(*participant);
  fdds::DomainParticipant& p = *impl->participant;
  fdds::Publisher* pub = p.create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  if (pub == nullptr) return fail(ErrorCode::kInternal, "could not create a DDS publisher");
  const auto makeWriter = [&](const char* name, fdds::TopicDataType* type,
                              fdds::DataWriter*& out) -> Expected<void> {
    auto topic = createTopic(p, name, type);
    if (!topic) return std::unexpected(topic.error());
    fdds::DataWriterQos q = pub->get_default_datawriter_qos();
    applySensorQos(q);
    out = pub->create_datawriter(*topic, q);
    if (out == nullptr) {
      return fail(ErrorCode::kInternal, fmt::format("could not create a DDS writer on {}", name));
    }
    return {};
  };
  for (auto [name, type, out] :
       {std::tuple{kColorImageTopic,
                   static_cast<fdds::TopicDataType*>(new sensor_msgs::msg::ImagePubSubType()),
                   &impl->color},
        std::tuple{kColorInfoTopic,
                   static_cast<fdds::TopicDataType*>(new sensor_msgs::msg::CameraInfoPubSubType()),
                   &impl->info},
        std::tuple{kDepthImageTopic,
                   static_cast<fdds::TopicDataType*>(new sensor_msgs::msg::ImagePubSubType()),
                   &impl->depth}}) {
    if (auto ok = makeWriter(name, type, *out); !ok) return std::unexpected(ok.error());
  }
  return std::unique_ptr<CameraPublisher>(new CameraPublisher(std::move(impl)));
}

Expected<void> CameraPublisher::publish(const ImageMsg& color, const CameraInfoMsg& info,
                                        const ImageMsg& depth) {
  auto c = toIdl(color);
  auto i = toIdl(info);
  if (!impl_->color->write(&c) || !impl_->info->write(&i)) {
    return fail(ErrorCode::kUnavailable, "DDS write of the camera frame failed");
  }
  if (depth.data.empty()) return {};
  auto d = toIdl(depth);
  if (!impl_->depth->write(&d)) {
    return fail(ErrorCode::kUnavailable, "DDS write of the depth image failed");
  }
  return {};
}

int CameraPublisher::matchedReaders(const char* topic) const {
  fdds::DataWriter* w = std::strcmp(topic, kColorImageTopic) == 0   ? impl_->color
                        : std::strcmp(topic, kColorInfoTopic) == 0  ? impl_->info
                        : std::strcmp(topic, kDepthImageTopic) == 0 ? impl_->depth
                                                                    : nullptr;
  fdds::PublicationMatchedStatus s;
  if (w == nullptr || w->get_publication_matched_status(s) != ReturnCode::RETCODE_OK) return 0;
  return s.current_count;
}

class CameraSubscriber::Impl {
 public:
  ~Impl() { participant.reset(); }  // the readers go before their listeners
  ParticipantPtr participant;
  std::vector<std::unique_ptr<fdds::DataReaderListener>> listeners;
  std::vector<std::pair<std::string, fdds::DataReader*>> readers;
};

CameraSubscriber::CameraSubscriber(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CameraSubscriber::~CameraSubscriber() = default;

Expected<std::unique_ptr<CameraSubscriber>> CameraSubscriber::create(const BusOptions& o,
                                                                     CameraCallbacks cb) {
  auto participant = createParticipant(o);
  if (!participant) return std::unexpected(participant.error());
  auto impl = std::make_unique<Impl>();
  impl->participant = std::move(*participant);
  fdds::DomainParticipant& p = *impl->participant;
  fdds::Subscriber* sub = p.create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (sub == nullptr) return fail(ErrorCode::kInternal, "could not create a DDS subscriber");
  const auto makeReader =
      [&](const char* name, fdds::TopicDataType* type,
          std::unique_ptr<fdds::DataReaderListener> listener) -> Expected<void> {
    auto topic = createTopic(p, name, type);
    if (!topic) return std::unexpected(topic.error());
    fdds::DataReaderQos q = sub->get_default_datareader_qos();
    applySensorQos(q);
    fdds::DataReader* r = sub->create_datareader(*topic, q, listener.get());
    if (r == nullptr) {
      return fail(ErrorCode::kInternal, fmt::format("could not create a DDS reader on {}", name));
    }
    impl->listeners.push_back(std::move(listener));
    impl->readers.emplace_back(name, r);
    return {};
  };
  if (cb.on_color) {
    auto fn = [f = cb.on_color](const sensor_msgs::msg::Image& s) { f(fromIdl(s)); };
    auto ok = makeReader(kColorImageTopic, new sensor_msgs::msg::ImagePubSubType(),
                         takeListener<sensor_msgs::msg::Image>(fn));
    if (!ok) return std::unexpected(ok.error());
  }
  if (cb.on_info) {
    auto fn = [f = cb.on_info](const sensor_msgs::msg::CameraInfo& s) { f(fromIdl(s)); };
    auto ok = makeReader(kColorInfoTopic, new sensor_msgs::msg::CameraInfoPubSubType(),
                         takeListener<sensor_msgs::msg::CameraInfo>(fn));
    if (!ok) return std::unexpected(ok.error());
  }
  if (cb.on_depth) {
    auto fn = [f = cb.on_depth](const sensor_msgs::msg::Image& s) { f(fromIdl(s)); };
    auto ok = makeReader(kDepthImageTopic, new sensor_msgs::msg::ImagePubSubType(),
                         takeListener<sensor_msgs::msg::Image>(fn));
    if (!ok) return std::unexpected(ok.error());
  }
  return std::unique_ptr<CameraSubscriber>(new CameraSubscriber(std::move(impl)));
}

int CameraSubscriber::matchedWriters(const char* topic) const {
  for (const auto& [name, r] : impl_->readers) {
    if (name != topic) continue;
    fdds::SubscriptionMatchedStatus s;
    if (r->get_subscription_matched_status(s) != ReturnCode::RETCODE_OK) return 0;
    return s.current_count;
  }
  return 0;
}

}  // namespace rfgrasp::api::dds
