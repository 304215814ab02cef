#include "daemon/latest_frame.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "api/router.hpp"
#include "api/test/memory_service.hpp"
#include "core/hw/testing/fakes.hpp"

namespace rfgrasp::daemon {
namespace {

// A 64 x 48 frame: the left half pure red, the right half pure blue (R G B bytes).
hw::RgbdFrame splitFrame(double stamp_s) {
  hw::RgbdFrame f;
  f.intrinsics.width_px = 64;
  f.intrinsics.height_px = 48;
  f.rgb.resize(64 * 48 * 3);
  for (int v = 0; v < 48; ++v) {
    for (int u = 0; u < 64; ++u) {
      std::uint8_t* px = &f.rgb[(v * 64 + u) * 3];
      px[0] = u < 32 ? 255 : 0;
      px[1] = 0;
      px[2] = u < 32 ? 0 : 255;
    }
  }
  f.depth_m.assign(64 * 48, 0.5f);
  f.stamp_s = stamp_s;
  return f;
}

api::HttpRequest get(const std::string& target) {
  return api::HttpRequest{"GET", target, {{"host", "127.0.0.1:8080"}}, ""};
}

class LatestFrameTest : public ::testing::Test {
 protected:
  hw::CameraIntrinsics intrinsics_ = splitFrame(0).intrinsics;
  hw::testing::FakeCamera camera_{intrinsics_};
  LatestFrameCamera frames_{camera_};
  api::testing::MemoryService svc_;
  api::Router router_{svc_, api::Authorizer::open(), ""};
  void SetUp() override { router_.setCameraImages(&frames_); }
};

TEST_F(LatestFrameTest, NoFrameBeforeAnyCapture) {
  EXPECT_FALSE(frames_.latestJpeg());
  EXPECT_EQ(frames_.frames(), 0);
  auto r = router_.handle(get("/v1/camera/latest.jpg"));
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(r.content_type, "application/problem+json");
  EXPECT_EQ(nlohmann::json::parse(r.body)["detail"],
            "no camera frame yet: the camera has not captured since the daemon started (a "
            "retrieve or sort captures)");
  // A failed capture keeps nothing either.
  EXPECT_FALSE(frames_.capture());
  EXPECT_FALSE(frames_.latestJpeg());
}

TEST_F(LatestFrameTest, CapturesPassThroughAndTheNewestIsServedAsJpeg) {
  camera_.push(splitFrame(1.5));
  auto frame = frames_.capture();
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->stamp_s, 1.5);
  EXPECT_EQ(frame->depth_m.size(), 64u * 48u);  // the engine gets the frame as the camera gave it
  EXPECT_EQ(frames_.intrinsics().width_px, 64);

  auto r = router_.handle(get("/v1/camera/latest.jpg"));
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.content_type, "image/jpeg");
  EXPECT_EQ(r.headers["ETag"], "\"frame-1\"");
  EXPECT_EQ(r.headers["Cache-Control"], "no-cache");
  const std::vector<std::uint8_t> bytes(r.body.begin(), r.body.end());
  const cv::Mat img = cv::imdecode(bytes, cv::IMREAD_COLOR);  // B G R
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 64);
  EXPECT_EQ(img.rows, 48);
  // The colours keep their sides (RGB was turned into what the encoder takes).
  const cv::Vec3b left = img.at<cv::Vec3b>(24, 8), right = img.at<cv::Vec3b>(24, 56);
  EXPECT_GT(left[2], 200);
  EXPECT_LT(left[0], 60);
  EXPECT_GT(right[0], 200);
  EXPECT_LT(right[2], 60);
}

TEST_F(LatestFrameTest, AnUnchangedFrameAnswers304AndANewOneANewTag) {
  camera_.push(splitFrame(1.0));
  ASSERT_TRUE(frames_.capture());
  auto poll = get("/v1/camera/latest.jpg");
  poll.headers["if-none-match"] = "\"frame-1\"";
  auto same = router_.handle(poll);
  EXPECT_EQ(same.status, 304);
  EXPECT_TRUE(same.body.empty());
  EXPECT_EQ(same.headers["ETag"], "\"frame-1\"");

  ASSERT_TRUE(frames_.capture());  // the fake repeats its last frame: a new capture all the same
  EXPECT_EQ(frames_.frames(), 2);
  auto fresh = router_.handle(poll);
  EXPECT_EQ(fresh.status, 200);
  EXPECT_EQ(fresh.headers["ETag"], "\"frame-2\"");
  EXPECT_EQ(frames_.latestJpeg()->sequence, 2);
}

TEST_F(LatestFrameTest, AFrameWithoutColourIsPassedOnNotKept) {
  hw::RgbdFrame depth_only = splitFrame(2.0);
  depth_only.rgb.clear();
  camera_.push(depth_only);
  EXPECT_TRUE(frames_.capture());
  EXPECT_EQ(frames_.frames(), 0);
  EXPECT_EQ(router_.handle(get("/v1/camera/latest.jpg")).status, 404);
}

TEST_F(LatestFrameTest, TheRouteNeedsAViewerAndOnlyGet) {
  auto auth = api::Authorizer::fromYaml(
      "tokens:\n  - {name: dash, token: \"viewer-token-1\", role: viewer}\n", "auth.yaml");
  ASSERT_TRUE(auth);
  api::Router router(svc_, *auth, "");
  router.setCameraImages(&frames_);
  camera_.push(splitFrame(1.0));
  ASSERT_TRUE(frames_.capture());
  EXPECT_EQ(router.handle(get("/v1/camera/latest.jpg")).status, 401);
  auto with_token = get("/v1/camera/latest.jpg");
  with_token.headers["authorization"] = "Bearer viewer-token-1";
  EXPECT_EQ(router.handle(with_token).status, 200);
  with_token.method = "POST";
  auto post = router.handle(with_token);
  EXPECT_EQ(post.status, 405);
  EXPECT_EQ(post.headers["Allow"], "GET");
}

}  // namespace
}  // namespace rfgrasp::daemon
