#include "drivers/ros_camera/ros_camera.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <limits>
#include <mutex>
#include <optional>

#include "drivers/ros_camera/dds_participant.hpp"
#include "drivers/ros_camera/image_codec.hpp"
#include "sensor_msgs/msg/CameraInfoPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"

namespace rfgrasp::drivers::ros_camera {

namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

namespace {

constexpr std::size_t kKeptFrames = 4;

double stampOf(const std_msgs::msg::Header& h) {
  return static_cast<double>(h.stamp().sec()) + 1e-9 * static_cast<double>(h.stamp().nanosec());
}

struct Received {
  sensor_msgs::msg::Image msg;
  Clock::time_point at;
  double stamp_s = 0.0;
};

ImageView viewOf(const sensor_msgs::msg::Image& m) {
  return ImageView{m.width(),          m.height(), m.step(), m.encoding(), m.is_bigendian() != 0,
                   std::span(m.data())};
}

}  // namespace

Expected<std::string> ddsTopicName(const std::string& ros_topic) {
  const bool ok = ros_topic.size() > 1 && ros_topic.front() == '/' && ros_topic.back() != '/' &&
                  ros_topic.find("//") == std::string::npos &&
                  ros_topic.find_first_not_of(
                      "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                      "0123456789_/") == std::string::npos;
  if (!ok) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("'{}' is not an absolute ROS 2 topic name (e.g. "
                            "/camera/camera/color/image_raw)",
                            ros_topic));
  }
  return "rt" + ros_topic;
}

struct RosCamera::Impl : public fdds::DataReaderListener {
  RosCameraOptions options;
  ParticipantPtr participant;
  fdds::DataReader* color = nullptr;
  fdds::DataReader* depth = nullptr;
  fdds::DataReader* info = nullptr;

  mutable std::mutex mutex;
  std::condition_variable arrived;
  std::deque<Received> colors, depths;
  std::optional<hw::CameraIntrinsics> from_info;
  RosCameraCounts counts;

  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo si;
    if (reader == info) {
      sensor_msgs::msg::CameraInfo m;
      while (reader->take_next_sample(&m, &si) == ReturnCode::RETCODE_OK) {
        if (!si.valid_data) continue;
        auto k = intrinsicsFromK(m.width(), m.height(), m.k(), options.intrinsics.depth_min_m,
                                 options.intrinsics.depth_max_m);
        std::lock_guard lock(mutex);
        ++counts.info;
        if (k) {
          from_info = *k;
        } else if (counts.info == 1) {
          spdlog::warn("camera: {}: {}", options.info_topic, k.error().message);
        }
      }
    } else {
      Received r;
      while (reader->take_next_sample(&r.msg, &si) == ReturnCode::RETCODE_OK) {
        if (!si.valid_data) continue;
        r.at = Clock::now();
        r.stamp_s = stampOf(r.msg.header());
        std::lock_guard lock(mutex);
        auto& q = reader == color ? colors : depths;
        ++(reader == color ? counts.color : counts.depth);
        q.push_back(std::move(r));
        if (q.size() > kKeptFrames) q.pop_front();
      }
    }
    arrived.notify_all();
  }

  // The newest colour frame that arrived after `since` with a depth frame close in stamp.
  std::optional<std::pair<const Received*, const Received*>> pairAfter(
      Clock::time_point since) const {
    for (auto c = colors.rbegin(); c != colors.rend(); ++c) {
      if (c->at < since) break;
      for (auto d = depths.rbegin(); d != depths.rend(); ++d) {
        if (d->at < since) break;
        if (std::abs(d->stamp_s - c->stamp_s) <= options.pair_tolerance_s) {
          return std::make_pair(&*c, &*d);
        }
      }
    }
    return std::nullopt;
  }

  Expected<void> subscribe() {
    auto p =
        createParticipant(options.domain_id, options.localhost_only, "rfgraspd_camera", "camera");
    if (!p) return std::unexpected(p.error());
    participant = std::move(*p);
    fdds::Subscriber* sub = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (sub == nullptr) return fail(ErrorCode::kInternal, "camera: no DDS subscriber");
    const auto makeReader = [&](const std::string& ros_topic, fdds::TopicDataType* type,
                                fdds::DataReader*& out) -> Expected<void> {
      fdds::TypeSupport ts(type);
      auto name = ddsTopicName(ros_topic);
      if (!name) return std::unexpected(name.error());
      ts.register_type(participant.get());
      fdds::Topic* topic =
          participant->create_topic(*name, ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
      if (topic == nullptr) {
        return fail(ErrorCode::kInternal, fmt::format("camera: no DDS topic {}", *name));
      }
      // The sensor-data profile of ROS 2: best effort, volatile, keep last 5.
      fdds::DataReaderQos rq = sub->get_default_datareader_qos();
      rq.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
      rq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
      rq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
      rq.history().depth = 5;
      out = sub->create_datareader(topic, rq, this);
      if (out == nullptr) {
        return fail(ErrorCode::kInternal, fmt::format("camera: no DDS reader on {}", *name));
      }
      return {};
    };
    if (auto ok = makeReader(options.color_topic, new sensor_msgs::msg::ImagePubSubType(), color);
        !ok) {
      return ok;
    }
    if (auto ok = makeReader(options.depth_topic, new sensor_msgs::msg::ImagePubSubType(), depth);
        !ok) {
      return ok;
    }
    return makeReader(options.info_topic, new sensor_msgs::msg::CameraInfoPubSubType(), info);
  }
};

RosCamera::RosCamera(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

RosCamera::~RosCamera() {
  // Readers first: no listener call may reach a half-destroyed Impl.
  impl_->participant.reset();
}

Expected<std::unique_ptr<RosCamera>> RosCamera::connect(const RosCameraOptions& options) {
  if (!(options.frame_timeout_s > 0.0) || !(options.pair_tolerance_s >= 0.0)) {
    return fail(ErrorCode::kInvalidArgument,
                "camera: frame_timeout_s must be positive and pair_tolerance_s not negative");
  }
  if (options.domain_id < 0 || options.domain_id > 232) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("camera: DDS domain id {} is out of range; expected 0..232",
                            options.domain_id));
  }
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  if (auto ok = impl->subscribe(); !ok) return std::unexpected(ok.error());
  return std::unique_ptr<RosCamera>(new RosCamera(std::move(impl)));
}

hw::CameraIntrinsics RosCamera::intrinsics() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->from_info.value_or(impl_->options.intrinsics);
}

RosCameraCounts RosCamera::counts() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->counts;
}

double RosCamera::secondsSinceLastFrame() const {
  std::lock_guard lock(impl_->mutex);
  if (impl_->colors.empty()) return std::numeric_limits<double>::infinity();
  return std::chrono::duration<double>(Clock::now() - impl_->colors.back().at).count();
}

Expected<void> RosCamera::waitForFrames(double timeout_s) {
  Impl& s = *impl_;
  std::unique_lock lock(s.mutex);
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(timeout_s));
  const auto all = [&] { return s.counts.color > 0 && s.counts.depth > 0 && s.counts.info > 0; };
  if (s.arrived.wait_until(lock, deadline, all)) return {};
  std::string silent;
  for (const auto& [n, topic] : {std::pair{s.counts.color, s.options.color_topic},
                                 {s.counts.depth, s.options.depth_topic},
                                 {s.counts.info, s.options.info_topic}}) {
    if (n == 0) silent += (silent.empty() ? "" : ", ") + topic;
  }
  return fail(ErrorCode::kUnavailable,
              fmt::format("camera: nothing on {} within {} s (is the camera node running on "
                          "DDS domain {}?)",
                          silent, timeout_s, s.options.domain_id));
}

Expected<hw::RgbdFrame> RosCamera::capture() {
  Impl& s = *impl_;
  const auto called = Clock::now();
  const auto deadline = called + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(s.options.frame_timeout_s));
  std::unique_lock lock(s.mutex);
  if (!s.arrived.wait_until(lock, deadline, [&] { return s.pairAfter(called).has_value(); })) {
    return fail(ErrorCode::kUnavailable,
                fmt::format("camera delivered no colour and depth pair within {} s ({} and {}; "
                            "{} colour and {} depth frames so far)",
                            s.options.frame_timeout_s, s.options.color_topic, s.options.depth_topic,
                            s.counts.color, s.counts.depth));
  }
  const auto [c, d] = *s.pairAfter(called);
  const sensor_msgs::msg::Image color = c->msg, depth = d->msg;
  const double stamp_s = c->stamp_s;
  const hw::CameraIntrinsics k = s.from_info.value_or(s.options.intrinsics);
  lock.unlock();
  auto rgb = colorToRgb(viewOf(color));
  if (!rgb) return std::unexpected(rgb.error().withContext(s.options.color_topic));
  auto metres = depthToMeters(viewOf(depth), s.options.depth_unit_m);
  if (!metres) return std::unexpected(metres.error().withContext(s.options.depth_topic));
  if (color.width() != depth.width() || color.height() != depth.height() ||
      static_cast<int>(color.width()) != k.width_px ||
      static_cast<int>(color.height()) != k.height_px) {
    return fail(ErrorCode::kParse,
                fmt::format("camera: colour {}x{}, depth {}x{} and intrinsics {}x{} differ; "
                            "subscribe to the depth aligned to colour",
                            color.width(), color.height(), depth.width(), depth.height(),
                            k.width_px, k.height_px));
  }
  hw::RgbdFrame frame;
  frame.intrinsics = k;
  frame.rgb = std::move(*rgb);
  frame.depth_m = std::move(*metres);
  frame.stamp_s = stamp_s;
  return frame;
}

}  // namespace rfgrasp::drivers::ros_camera
