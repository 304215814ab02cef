// The camera topics with the ROS 2 standard types (drivers/ros_msgs).
#include "api/dds/camera_topics.hpp"

#include <fmt/format.h>

#include "api/dds/participant.hpp"
#include "sensor_msgs/msg/CameraInfoPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"

namespace rfgrasp::api::dds {

namespace fdds = eprosima::fastdds::dds;

namespace {

std_msgs::msg::Header header(const RosTime& t, const std::string& frame) {
  std_msgs::msg::Header h;
  h.stamp(timeToIdl(t));
  h.frame_id(frame);
  return h;
}

RosTime stampOf(const std_msgs::msg::Header& h) { return timeFromIdl(h.stamp()); }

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
  std::unique_ptr<WriterSet> set;
  fdds::DataWriter* color = nullptr;
  fdds::DataWriter* info = nullptr;
  fdds::DataWriter* depth = nullptr;
};

CameraPublisher::CameraPublisher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CameraPublisher::~CameraPublisher() = default;

Expected<std::unique_ptr<CameraPublisher>> CameraPublisher::create(const BusOptions& o) {
  auto set = WriterSet::create(o);
  if (!set) return std::unexpected(set.error());
  auto impl = std::make_unique<Impl>();
  impl->set = std::move(*set);
  const auto qos = [](fdds::DataWriterQos& q) { applySensorQos(q); };
  auto color = impl->set->add(kColorImageTopic, new sensor_msgs::msg::ImagePubSubType(), qos);
  if (!color) return std::unexpected(color.error());
  auto info = impl->set->add(kColorInfoTopic, new sensor_msgs::msg::CameraInfoPubSubType(), qos);
  if (!info) return std::unexpected(info.error());
  auto depth = impl->set->add(kDepthImageTopic, new sensor_msgs::msg::ImagePubSubType(), qos);
  if (!depth) return std::unexpected(depth.error());
  impl->color = *color;
  impl->info = *info;
  impl->depth = *depth;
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

int CameraPublisher::matchedReaders(const char* topic) const { return impl_->set->matched(topic); }

class CameraSubscriber::Impl {
 public:
  std::unique_ptr<ReaderSet> set;
};

CameraSubscriber::CameraSubscriber(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CameraSubscriber::~CameraSubscriber() = default;

Expected<std::unique_ptr<CameraSubscriber>> CameraSubscriber::create(const BusOptions& o,
                                                                     CameraCallbacks cb) {
  auto set = ReaderSet::create(o);
  if (!set) return std::unexpected(set.error());
  auto impl = std::make_unique<Impl>();
  impl->set = std::move(*set);
  const auto qos = [](fdds::DataReaderQos& q) { applySensorQos(q); };
  const auto images = [&](const char* topic, std::function<void(const ImageMsg&)> fn) {
    return impl->set->add(topic, new sensor_msgs::msg::ImagePubSubType(), qos,
                          takeListener<sensor_msgs::msg::Image>(
                              [fn](const sensor_msgs::msg::Image& s) { fn(fromIdl(s)); }));
  };
  if (cb.on_color) {
    if (auto ok = images(kColorImageTopic, cb.on_color); !ok) return std::unexpected(ok.error());
  }
  if (cb.on_depth) {
    if (auto ok = images(kDepthImageTopic, cb.on_depth); !ok) return std::unexpected(ok.error());
  }
  if (cb.on_info) {
    auto ok = impl->set->add(
        kColorInfoTopic, new sensor_msgs::msg::CameraInfoPubSubType(), qos,
        takeListener<sensor_msgs::msg::CameraInfo>(
            [f = cb.on_info](const sensor_msgs::msg::CameraInfo& s) { f(fromIdl(s)); }));
    if (!ok) return std::unexpected(ok.error());
  }
  return std::unique_ptr<CameraSubscriber>(new CameraSubscriber(std::move(impl)));
}

int CameraSubscriber::matchedWriters(const char* topic) const { return impl_->set->matched(topic); }

}  // namespace rfgrasp::api::dds
