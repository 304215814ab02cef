#include "daemon/dds_bridge.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstring>

#include "api/codecs.hpp"
#include "api/dds/bus.hpp"
#include "api/dds/camera_topics.hpp"
#include "api/dds/markers.hpp"
#include "api/dds/robot_state.hpp"
#include "daemon/robot_state_topics.hpp"

namespace rfgrasp::daemon {

namespace {
using Clock = std::chrono::steady_clock;
/// Events waiting for the bridge's thread beyond this are dropped (and counted): DDS is an
/// observer, so it must never hold the daemon's memory hostage. REST keeps every event.
constexpr std::size_t kMaxQueued = 10000;
/// After events, the state is sampled again this much later: some changes (busy -> idle)
/// land just after the event that announces them.
constexpr auto kSettle = std::chrono::milliseconds(100);
}  // namespace

Expected<std::unique_ptr<DdsBridge>> DdsBridge::start(
    api::Service& service, const config::DdsConfig& config,
    std::shared_ptr<const robot::RobotModel> robot) {
  api::dds::BusOptions o;
  o.domain_id = config.domain_id;
  o.localhost_only = config.localhost_only;
  o.participant_name = "rfgraspd/" + config.cell_id;
  auto publisher = api::dds::Publisher::create(o);
  if (!publisher) return std::unexpected(publisher.error());
  std::unique_ptr<api::dds::RobotStatePublisher> robot_publisher;
  if (robot) {
    o.participant_name = "rfgraspd/" + config.cell_id + "/robot_state";
    auto made = api::dds::RobotStatePublisher::create(o);
    if (!made) return std::unexpected(made.error());
    robot_publisher = std::move(*made);
  }
  o.participant_name = "rfgraspd/" + config.cell_id + "/camera";
  auto camera_publisher = api::dds::CameraPublisher::create(o);
  if (!camera_publisher) return std::unexpected(camera_publisher.error());
  o.participant_name = "rfgraspd/" + config.cell_id + "/markers";
  auto marker_publisher = api::dds::MarkerPublisher::create(o);
  if (!marker_publisher) return std::unexpected(marker_publisher.error());
  return std::unique_ptr<DdsBridge>(new DdsBridge(
      service, config, std::move(*publisher), std::move(robot), std::move(robot_publisher),
      std::move(*camera_publisher), std::move(*marker_publisher)));
}

DdsBridge::DdsBridge(api::Service& service, const config::DdsConfig& config,
                     std::unique_ptr<api::dds::Publisher> publisher,
                     std::shared_ptr<const robot::RobotModel> robot,
                     std::unique_ptr<api::dds::RobotStatePublisher> robot_publisher,
                     std::unique_ptr<api::dds::CameraPublisher> camera_publisher,
                     std::unique_ptr<api::dds::MarkerPublisher> marker_publisher)
    : service_(service),
      cell_id_(config.cell_id),
      period_s_(config.cell_state_period_s),
      publisher_(std::move(publisher)),
      joint_period_s_(config.joint_state_period_s),
      robot_(std::move(robot)),
      robot_publisher_(std::move(robot_publisher)),
      camera_publisher_(std::move(camera_publisher)),
      marker_publisher_(std::move(marker_publisher)) {
  subscription_ = service_.subscribe([this](const api::EventRecord& e) {
    {
      std::lock_guard lock(mutex_);
      if (queue_.size() >= kMaxQueued) {
        queue_.pop_front();
        if (dropped_++ % 1000 == 0) {
          spdlog::warn("DDS: the bridge is behind; {} event(s) dropped from DDS (REST has them)",
                       dropped_);
        }
      }
      queue_.push_back(e);
    }
    wake_.notify_one();
  });
  thread_ = std::thread([this] { loop(); });
}

DdsBridge::~DdsBridge() {
  subscription_.reset();  // no more events come in
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_one();
  if (thread_.joinable()) thread_.join();
  if (!publisher_->flush(1.0)) {
    spdlog::warn("DDS: some readers had not acknowledged the last samples when the daemon left");
  }
}

long DdsBridge::published() const {
  std::lock_guard lock(mutex_);
  return published_;
}

void DdsBridge::loop() {
  // What a restarted daemon already knows: its state and the last inventory (journaled).
  publishCellState(false);
  if (auto tags = service_.tags()) scene_.setTags(*tags);
  publishMarkers();
  if (auto done = service_.tasks(engine::TaskState::kSucceeded, 200)) {
    for (const auto& t : *done) {
      if (t.spec.kind == engine::TaskKind::kInventory) {
        publishInventory(t.id);
        break;
      }
    }
  }
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_s_));
  auto next_periodic = Clock::now() + period;
  const auto joint_period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(joint_period_s_));
  constexpr auto kNever = Clock::time_point::max();
  auto next_joints = robot_publisher_ ? Clock::now() : kNever;
  auto recheck = kNever;  // when to sample the state again after events
  while (true) {
    std::deque<api::EventRecord> events;
    std::optional<hw::RgbdFrame> frame;
    bool stopping = false;
    {
      std::unique_lock lock(mutex_);
      wake_.wait_until(lock, std::min({recheck, next_periodic, next_joints}),
                       [this] { return stopping_ || !queue_.empty() || frame_.has_value(); });
      events.swap(queue_);
      frame.swap(frame_);
      stopping = stopping_;
    }
    if (frame) publishFrame(*frame);
    bool scene_changed = false;
    for (const auto& e : events) {
      scene_changed = scene_.update(e) || scene_changed;
      const auto msg = api::dds::toMessage(e, cell_id_);
      if (auto ok = publisher_->publish(msg); !ok) {
        spdlog::warn("DDS: event {}: {}", e.id, ok.error().message);
      }
      if (msg.type == "task.finished" && msg.state == "succeeded" && !msg.task_id.empty()) {
        auto t = service_.task(msg.task_id);
        if (t && t->spec.kind == engine::TaskKind::kInventory) {
          publishInventory(msg.task_id);
          scene_changed = true;
        }
      }
    }
    if (scene_changed) publishMarkers();
    if (!events.empty()) {
      std::lock_guard lock(mutex_);
      published_ += static_cast<long>(events.size());
    }
    const auto now = Clock::now();
    if (now >= next_joints) {
      publishRobotState();
      next_joints = now + joint_period;
    }
    if (now >= next_periodic || stopping) {
      publishCellState(false);
      next_periodic = now + period;
    } else if (!events.empty() || now >= recheck) {
      publishCellState(true);
    }
    if (!events.empty()) {
      recheck = now + kSettle;
    } else if (now >= recheck) {
      recheck = kNever;
    }
    if (stopping) return;
  }
}

void DdsBridge::publishCellState(bool only_if_changed) {
  auto cell = service_.cell();
  if (!cell) {
    spdlog::warn("DDS: cell state: {}", cell.error().message);
    return;
  }
  auto plugins = service_.plugins();
  auto msg =
      api::dds::toMessage(*cell, plugins ? *plugins : std::vector<api::PluginStatus>{}, cell_id_);
  msg.at = api::nowRfc3339();
  msg.stamp = api::dds::RosTime::fromRfc3339(msg.at);
  if (only_if_changed && last_state_ && msg.sameStateAs(*last_state_)) return;
  if (auto ok = publisher_->publish(msg); !ok) {
    spdlog::warn("DDS: cell state: {}", ok.error().message);
    return;
  }
  last_state_ = std::move(msg);
}

void DdsBridge::onFrame(const hw::RgbdFrame& frame) {
  // Best effort and volatile: a frame nobody reads now is delivered to no one, so the engine's
  // thread does not copy it.
  if (camera_publisher_->matchedReaders(api::dds::kColorImageTopic) == 0 &&
      camera_publisher_->matchedReaders(api::dds::kColorInfoTopic) == 0 &&
      camera_publisher_->matchedReaders(api::dds::kDepthImageTopic) == 0) {
    return;
  }
  {
    std::lock_guard lock(mutex_);
    frame_ = frame;
  }
  wake_.notify_one();
}

void DdsBridge::publishFrame(const hw::RgbdFrame& f) {
  const auto& in = f.intrinsics;
  const auto w = static_cast<std::uint32_t>(in.width_px);
  const auto h = static_cast<std::uint32_t>(in.height_px);
  if (f.rgb.size() != static_cast<std::size_t>(w) * h * 3) return;  // no colour: nothing to show
  const auto stamp = api::dds::RosTime::fromSeconds(f.stamp_s);
  const std::string frame_id = kCameraFrame;
  api::dds::ImageMsg color{stamp, frame_id, h, w, "rgb8", 0, 3 * w, f.rgb};
  api::dds::CameraInfoMsg info;
  info.stamp = stamp;
  info.frame_id = frame_id;
  info.height = h;
  info.width = w;
  info.d = {0.0, 0.0, 0.0, 0.0, 0.0};
  info.k = {in.fx_px, 0.0, in.cx_px, 0.0, in.fy_px, in.cy_px, 0.0, 0.0, 1.0};
  info.r = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  info.p = {in.fx_px, 0.0, in.cx_px, 0.0, 0.0, in.fy_px, in.cy_px, 0.0, 0.0, 0.0, 1.0, 0.0};
  api::dds::ImageMsg depth{stamp, frame_id, h, w, "32FC1", 0, 4 * w, {}};
  if (f.depth_m.size() == static_cast<std::size_t>(w) * h) {
    depth.data.resize(f.depth_m.size() * sizeof(float));
    std::memcpy(depth.data.data(), f.depth_m.data(), depth.data.size());  // little-endian host
  }
  if (auto ok = camera_publisher_->publish(color, info, depth); !ok) {
    spdlog::warn("DDS: camera: {}", ok.error().message);
  }
}

void DdsBridge::publishMarkers() {
  const auto stamp = api::dds::RosTime::fromSeconds(
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count());
  if (auto ok = marker_publisher_->publish(scene_.markers(stamp)); !ok) {
    spdlog::warn("DDS: markers: {}", ok.error().message);
  }
}

void DdsBridge::publishRobotState() {
  auto cell = service_.cell();
  if (!cell) return;  // said by publishCellState
  const auto stamp = api::dds::RosTime::fromSeconds(
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count());
  if (!static_published_) {
    // Transient local: written once, a late joiner still gets them.
    if (auto ok = robot_publisher_->publishTransforms(staticTransforms(*robot_, stamp), true);
        !ok) {
      spdlog::warn("DDS: tf_static: {}", ok.error().message);
    }
    static_published_ = true;
  }
  const auto sample = robotState(*robot_, cell->q_rad, stamp);
  if (auto ok = robot_publisher_->publishJoints(sample.joints); !ok) {
    spdlog::warn("DDS: joint_states: {}", ok.error().message);
  }
  if (sample.transforms.empty()) return;
  if (auto ok = robot_publisher_->publishTransforms(sample.transforms, false); !ok) {
    spdlog::warn("DDS: tf: {}", ok.error().message);
  }
}

void DdsBridge::publishInventory(const std::string& task_id) {
  auto tags = service_.tags();
  if (!tags) return;  // no inventory yet
  scene_.setTags(*tags);
  auto msg = api::dds::toMessage(*tags, task_id, cell_id_);
  msg.at = api::nowRfc3339();
  msg.stamp = api::dds::RosTime::fromRfc3339(msg.at);
  if (auto ok = publisher_->publish(msg); !ok) spdlog::warn("DDS: tags: {}", ok.error().message);
}

}  // namespace rfgrasp::daemon
