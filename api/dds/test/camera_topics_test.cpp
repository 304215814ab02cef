// The camera topics over a real Fast DDS domain on the loopback, with ROS 2's sensor data QoS
// and type names (sensor_msgs::msg::dds_::Image_, sensor_msgs::msg::dds_::CameraInfo_).
#include "api/dds/camera_topics.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <thread>

#include "api/dds/test/inbox.hpp"

namespace rfgrasp::api::dds {
namespace {

using testing::Inbox;

TEST(CameraTopicsTest, AFrameArrivesAsImageCameraInfoAndDepth) {
  BusOptions bus;
  bus.domain_id = 100 + static_cast<int>((::getpid() + 13) % 120);
  Inbox<ImageMsg> colors, depths;
  Inbox<CameraInfoMsg> infos;
  CameraCallbacks cb;
  cb.on_color = colors.sink();
  cb.on_info = infos.sink();
  cb.on_depth = depths.sink();
  auto sub = CameraSubscriber::create(bus, cb);
  ASSERT_TRUE(sub) << sub.error().message;
  auto pub = CameraPublisher::create(bus);
  ASSERT_TRUE(pub) << pub.error().message;
  // Best effort and volatile: only what is written after the match arrives.
  for (int i = 0; i < 250 && ((*pub)->matchedReaders(kColorImageTopic) < 1 ||
                              (*pub)->matchedReaders(kColorInfoTopic) < 1 ||
                              (*pub)->matchedReaders(kDepthImageTopic) < 1);
       ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ((*pub)->matchedReaders(kDepthImageTopic), 1);

  constexpr std::uint32_t w = 64, h = 48;
  ImageMsg color{RosTime{1714557600, 5}, "camera_color_optical_frame", h, w, "rgb8", 0, 3 * w, {}};
  for (std::uint32_t i = 0; i < 3 * w * h; ++i) color.data.push_back(static_cast<std::uint8_t>(i));
  CameraInfoMsg info;
  info.stamp = color.stamp;
  info.frame_id = color.frame_id;
  info.height = h;
  info.width = w;
  info.d = {0, 0, 0, 0, 0};
  info.k = {61.5, 0, 32, 0, 61.5, 24, 0, 0, 1};
  info.r = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.p = {61.5, 0, 32, 0, 0, 61.5, 24, 0, 0, 0, 1, 0};
  std::vector<float> metres(w * h, 0.75f);
  metres[0] = 0.0f;  // no depth
  ImageMsg depth{color.stamp, color.frame_id, h, w, "32FC1", 0, 4 * w, {}};
  depth.data.resize(metres.size() * sizeof(float));
  std::memcpy(depth.data.data(), metres.data(), depth.data.size());
  // A best-effort sample can be lost on a busy machine: write until one of each has come.
  for (int i = 0;
       i < 50 && (colors.items().empty() || infos.items().empty() || depths.items().empty()); ++i) {
    ASSERT_TRUE((*pub)->publish(color, info, depth));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const auto c = colors.waitFor([](const ImageMsg&) { return true; }, 5.0);
  const auto k = infos.waitFor([](const CameraInfoMsg&) { return true; }, 5.0);
  const auto d = depths.waitFor([](const ImageMsg&) { return true; }, 5.0);
  ASSERT_TRUE(c && k && d);
  EXPECT_EQ(*c, color);
  EXPECT_EQ(*k, info);
  EXPECT_EQ(*d, depth);
  std::vector<float> back(w * h);
  std::memcpy(back.data(), d->data.data(), d->data.size());
  EXPECT_EQ(back[0], 0.0f);
  EXPECT_EQ(back[1], 0.75f);
}

}  // namespace
}  // namespace rfgrasp::api::dds
