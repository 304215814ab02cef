// The camera driver against the camera node emulator over DDS on the loopback: frames from a
// scripted camera with exact pixels, and from the simulated cell's renderer.
#include "drivers/ros_camera/ros_camera.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "core/hw/testing/fakes.hpp"
#include "sim/ros_camera_emulator/ros_camera_emulator.hpp"

namespace rfgrasp::drivers::ros_camera {
namespace {

// A domain of this test process's own, so that parallel tests do not hear each other.
int testDomain() { return 10 + static_cast<int>(::getpid() % 100); }

hw::CameraIntrinsics smallIntrinsics() {
  hw::CameraIntrinsics k;
  k.width_px = 64;
  k.height_px = 48;
  k.fx_px = 60.0;
  k.fy_px = 61.0;
  k.cx_px = 32.0;
  k.cy_px = 24.0;
  return k;
}

// Pixel (x, y) is (x, y, 7); depth 0.5 m + 1 mm per column.
hw::RgbdFrame patternFrame() {
  hw::RgbdFrame f;
  f.intrinsics = smallIntrinsics();
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 64; ++x) {
      f.rgb.insert(f.rgb.end(), {static_cast<std::uint8_t>(x), static_cast<std::uint8_t>(y), 7});
      f.depth_m.push_back(0.5f + 0.001f * static_cast<float>(x));
    }
  }
  return f;
}

class RosCameraTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fake_.push(patternFrame());
    sim::RosCameraEmulatorOptions eo;
    eo.domain_id = testDomain();
    eo.rate_hz = 30.0;
    auto emu = sim::RosCameraEmulator::start(fake_, eo);
    ASSERT_TRUE(emu) << emu.error().message;
    emu_ = std::move(*emu);
    options_.domain_id = testDomain();
    options_.localhost_only = true;
    auto cam = RosCamera::connect(options_);
    ASSERT_TRUE(cam) << cam.error().message;
    camera_ = std::move(*cam);
    auto ok = camera_->waitForFrames(10.0);
    ASSERT_TRUE(ok) << ok.error().message;
  }
  void TearDown() override {
    camera_.reset();
    emu_.reset();
  }

  hw::testing::FakeCamera fake_{smallIntrinsics()};
  std::unique_ptr<sim::RosCameraEmulator> emu_;
  RosCameraOptions options_;
  std::unique_ptr<RosCamera> camera_;
};

TEST_F(RosCameraTest, ACaptureIsAPairThatArrivedAfterTheCallWithTheInfosIntrinsics) {
  const auto before = camera_->counts();
  auto f = camera_->capture();
  ASSERT_TRUE(f) << f.error().message;
  EXPECT_GT(camera_->counts().color, before.color);  // not one that was already there
  EXPECT_EQ(f->intrinsics.width_px, 64);
  EXPECT_DOUBLE_EQ(f->intrinsics.fy_px, 61.0);
  EXPECT_DOUBLE_EQ(camera_->intrinsics().fx_px, 60.0);
  ASSERT_EQ(f->rgb.size(), 64u * 48u * 3u);
  ASSERT_EQ(f->depth_m.size(), 64u * 48u);
  const std::size_t at = 10 * 64 + 20;  // (x 20, y 10)
  EXPECT_EQ(f->rgb[3 * at], 20);
  EXPECT_EQ(f->rgb[3 * at + 1], 10);
  EXPECT_EQ(f->rgb[3 * at + 2], 7);
  EXPECT_NEAR(f->depth_m[at], 0.52, 5e-4);  // millimetres on the wire
  EXPECT_GT(f->stamp_s, 1.0e9);             // the node's clock: seconds since the epoch
}

TEST_F(RosCameraTest, ACameraThatStopsPublishingIsUnavailableNamingItsTopics) {
  emu_->setPublishing(false);
  // A pair the node wrote just before it stopped may still be on its way (best effort, keep
  // last 5): let it land first, so that what capture() waits for is the silence.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  auto f = camera_->capture();
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().code, ErrorCode::kUnavailable);
  EXPECT_NE(f.error().message.find("camera delivered no colour and depth pair within 1 s "
                                   "(/camera/camera/color/image_raw and "
                                   "/camera/camera/aligned_depth_to_color/image_raw;"),
            std::string::npos)
      << f.error().message;
  emu_->setPublishing(true);
  EXPECT_TRUE(camera_->capture());
}

TEST_F(RosCameraTest, ColourAndDepthOutOfStepDoNotPair) {
  emu_->setDepthStampOffset(0.5);
  EXPECT_FALSE(camera_->capture());
  emu_->setDepthStampOffset(0.0);
  EXPECT_TRUE(camera_->capture());
}

TEST(RosCameraStartTest, NoCameraNodeIsNamedTopicByTopic) {
  RosCameraOptions o;
  o.domain_id = testDomain() + 110;  // nobody publishes there
  o.localhost_only = true;
  auto cam = RosCamera::connect(o);
  ASSERT_TRUE(cam) << cam.error().message;
  auto ok = (*cam)->waitForFrames(0.3);
  ASSERT_FALSE(ok);
  EXPECT_EQ(ok.error().message,
            "camera: nothing on /camera/camera/color/image_raw, "
            "/camera/camera/aligned_depth_to_color/image_raw, /camera/camera/color/camera_info "
            "within 0.3 s (is the camera node running on DDS domain " +
                std::to_string(o.domain_id) + "?)");
  o.domain_id = 300;
  EXPECT_EQ(RosCamera::connect(o).error().message,
            "camera: DDS domain id 300 is out of range; expected 0..232");
  o.domain_id = 0;
  o.color_topic = "camera/color";
  EXPECT_EQ(RosCamera::connect(o).error().message,
            "'camera/color' is not an absolute ROS 2 topic name (e.g. "
            "/camera/camera/color/image_raw)");
}

}  // namespace
}  // namespace rfgrasp::drivers::ros_camera
