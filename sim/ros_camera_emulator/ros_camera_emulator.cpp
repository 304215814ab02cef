#include "sim/ros_camera_emulator/ros_camera_emulator.hpp"

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <mutex>
#include <optional>
#include <thread>

#include "drivers/ros_camera/dds_participant.hpp"
#include "sensor_msgs/msg/CameraInfoPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"

namespace rfgrasp::sim {

namespace fdds = eprosima::fastdds::dds;

namespace {

std_msgs::msg::Header header(double stamp_s, const std::string& frame_id) {
  std_msgs::msg::Header h;
  const double sec = std::floor(stamp_s);
  h.stamp().sec(static_cast<std::int32_t>(sec));
  h.stamp().nanosec(static_cast<std::uint32_t>(std::lround((stamp_s - sec) * 1e9) % 1000000000));
  h.frame_id(frame_id);
  return h;
}

}  // namespace

struct RosCameraEmulator::Impl {
  hw::Camera* camera = nullptr;
  RosCameraEmulatorOptions options;
  drivers::ros_camera::ParticipantPtr participant;
  fdds::DataWriter* color = nullptr;
  fdds::DataWriter* depth = nullptr;
  fdds::DataWriter* info = nullptr;
  std::thread thread;
  std::mutex mutex;
  std::condition_variable wake;
  bool quit = false;
  std::atomic<bool> publishing{true};
  std::atomic<double> depth_offset_s{0.0};
  std::atomic<std::uint64_t> published{0}, rendered{0};
  // The last render and the scene time it showed.
  std::optional<hw::RgbdFrame> last;
  double last_scene_s = -1.0;

  Expected<void> open() {
    auto p = drivers::ros_camera::createParticipant(
        options.domain_id, options.localhost_only, "realsense2_camera_emulator", "camera emulator");
    if (!p) return std::unexpected(p.error());
    participant = std::move(*p);
    fdds::Publisher* pub = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    if (pub == nullptr) return fail(ErrorCode::kInternal, "camera emulator: no DDS publisher");
    const auto makeWriter = [&](const std::string& ros_topic, fdds::TopicDataType* type,
                                fdds::DataWriter*& out) -> Expected<void> {
      fdds::TypeSupport ts(type);
      ts.register_type(participant.get());
      const std::string name = "rt" + ros_topic;
      fdds::Topic* topic =
          participant->create_topic(name, ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
      if (topic == nullptr) {
        return fail(ErrorCode::kInternal, fmt::format("camera emulator: no topic {}", name));
      }
      // As the camera node publishes: sensor data (best effort, volatile, keep last), and
      // asynchronously, since an image is larger than one datagram and goes in fragments.
      fdds::DataWriterQos wq = pub->get_default_datawriter_qos();
      wq.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
      wq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
      wq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
      wq.history().depth = 1;
      wq.publish_mode().kind = fdds::ASYNCHRONOUS_PUBLISH_MODE;
      out = pub->create_datawriter(topic, wq);
      if (out == nullptr) {
        return fail(ErrorCode::kInternal, fmt::format("camera emulator: no writer on {}", name));
      }
      return {};
    };
    if (auto ok = makeWriter(options.color_topic, new sensor_msgs::msg::ImagePubSubType(), color);
        !ok) {
      return ok;
    }
    if (auto ok = makeWriter(options.depth_topic, new sensor_msgs::msg::ImagePubSubType(), depth);
        !ok) {
      return ok;
    }
    return makeWriter(options.info_topic, new sensor_msgs::msg::CameraInfoPubSubType(), info);
  }

  // One frame: rendered when the scene changed, published with the wall clock's stamp.
  void publishOne() {
    const double scene_s = options.scene_time_s ? options.scene_time_s() : -1.0;
    if (!last || !options.scene_time_s || scene_s != last_scene_s) {
      auto frame = camera->capture();
      if (!frame) return;  // a camera without frames publishes none
      last = std::move(*frame);
      last_scene_s = scene_s;
      ++rendered;
    }
    const hw::RgbdFrame& f = *last;
    const auto& k = f.intrinsics;
    const double stamp_s =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    const auto w = static_cast<std::uint32_t>(k.width_px),
               h = static_cast<std::uint32_t>(k.height_px);
    sensor_msgs::msg::Image c;
    c.header(header(stamp_s, options.frame_id));
    c.width(w);
    c.height(h);
    c.encoding("rgb8");
    c.is_bigendian(0);
    c.step(3 * w);
    c.data(f.rgb);
    sensor_msgs::msg::Image d;
    d.header(header(stamp_s + depth_offset_s.load(), options.frame_id));
    d.width(w);
    d.height(h);
    d.encoding("16UC1");
    d.is_bigendian(0);
    d.step(2 * w);
    std::vector<std::uint8_t> mm(2 * f.depth_m.size());
    for (std::size_t i = 0; i < f.depth_m.size(); ++i) {
      const double v = std::clamp(std::round(f.depth_m[i] * 1000.0), 0.0, 65535.0);
      const auto u = static_cast<std::uint16_t>(v);
      mm[2 * i] = static_cast<std::uint8_t>(u & 0xFF);
      mm[2 * i + 1] = static_cast<std::uint8_t>(u >> 8);
    }
    d.data(std::move(mm));
    sensor_msgs::msg::CameraInfo ci;
    ci.header(header(stamp_s, options.frame_id));
    ci.width(w);
    ci.height(h);
    ci.distortion_model("plumb_bob");
    ci.d(std::vector<double>(5, 0.0));
    ci.k({k.fx_px, 0, k.cx_px, 0, k.fy_px, k.cy_px, 0, 0, 1});
    ci.r({1, 0, 0, 0, 1, 0, 0, 0, 1});
    ci.p({k.fx_px, 0, k.cx_px, 0, 0, k.fy_px, k.cy_px, 0, 0, 0, 1, 0});
    info->write(&ci);
    color->write(&c);
    depth->write(&d);
    ++published;
  }

  void run() {
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / options.rate_hz));
    auto next = std::chrono::steady_clock::now();
    std::unique_lock lock(mutex);
    while (!quit) {
      lock.unlock();
      if (publishing) publishOne();
      lock.lock();
      next += period;
      const auto now = std::chrono::steady_clock::now();
      if (next < now) next = now;  // rendering fell behind: keep the rate, skip the backlog
      wake.wait_until(lock, next, [&] { return quit; });
    }
  }
};

RosCameraEmulator::RosCameraEmulator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

RosCameraEmulator::~RosCameraEmulator() {
  {
    std::lock_guard lock(impl_->mutex);
    impl_->quit = true;
  }
  impl_->wake.notify_all();
  if (impl_->thread.joinable()) impl_->thread.join();
  impl_->participant.reset();
}

Expected<std::unique_ptr<RosCameraEmulator>> RosCameraEmulator::start(
    hw::Camera& camera, const RosCameraEmulatorOptions& o) {
  if (!(o.rate_hz > 0.0 && o.rate_hz <= 90.0)) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("camera emulator: rate {} Hz is outside (0, 90]", o.rate_hz));
  }
  if (o.domain_id < 0 || o.domain_id > 232) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("camera emulator: DDS domain id {} is outside 0..232", o.domain_id));
  }
  auto impl = std::make_unique<Impl>();
  impl->camera = &camera;
  impl->options = o;
  if (auto ok = impl->open(); !ok) return std::unexpected(ok.error());
  Impl* raw = impl.get();
  impl->thread = std::thread([raw] { raw->run(); });
  return std::unique_ptr<RosCameraEmulator>(new RosCameraEmulator(std::move(impl)));
}

void RosCameraEmulator::setPublishing(bool publishing) { impl_->publishing = publishing; }
void RosCameraEmulator::setDepthStampOffset(double offset_s) { impl_->depth_offset_s = offset_s; }
std::uint64_t RosCameraEmulator::published() const { return impl_->published; }
std::uint64_t RosCameraEmulator::rendered() const { return impl_->rendered; }

}  // namespace rfgrasp::sim
