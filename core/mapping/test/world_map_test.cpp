#include "core/mapping/world_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/mapping/test/scenes.hpp"

namespace rfgrasp::mapping {
namespace {

using geometry::Vec3;
using testing::TruthClass;

class WorldMapTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto m = WorldMap::create(MapConfig{});
    ASSERT_TRUE(m.has_value()) << m.error().message;
    map_.emplace(std::move(*m));
  }
  WorldMap& map() { return *map_; }
  std::optional<WorldMap> map_;
  hw::CameraIntrinsics intrinsics_;
};

TEST_F(WorldMapTest, GridCoversWorkspaceWithMargin) {
  const GridInfo& g = map().grid();
  EXPECT_DOUBLE_EQ(g.voxel_size_m, 0.01);
  const Vec3 hi = g.origin_W + g.size.cast<double>() * g.voxel_size_m;
  EXPECT_LE(g.origin_W.x(), 0.25 - 0.03 + 1e-9);
  EXPECT_GE(hi.z(), 0.4 + 0.03 - 1e-9);
  EXPECT_EQ(map().state(Vec3(0.6, 0.0, 0.1)), VoxelState::kUnknown);
  EXPECT_EQ(map().counts().free + map().counts().occupied, 0);
}

TEST_F(WorldMapTest, SingleViewMatchesGroundTruth) {
  const auto scene = test::boxScene();
  const auto T = test::frontPose();
  const auto frame = testing::renderDepth(scene, intrinsics_, T);
  auto stats = map().integrate(frame);
  ASSERT_TRUE(stats.has_value()) << stats.error().message;
  EXPECT_GT(stats->endpoint_voxels, 1000);
  EXPECT_GT(stats->free_voxels, 10000);
  EXPECT_LT(stats->endpoint_voxels, stats->pixels_used);  // one update per voxel
  // The top rows look past the table's far edge: nothing there, depth 0.
  EXPECT_GT(stats->pixels_invalid, 0);
  EXPECT_EQ(stats->pixels_used + stats->pixels_invalid + stats->pixels_max_range, 640 * 480);

  // Every decidable voxel of the workspace in view, classified against the analytic scene.
  const GridInfo& g = map().grid();
  int decided = 0, correct = 0, occluded = 0, occluded_unknown = 0;
  for (int k = 0; k < g.size.z(); ++k)
    for (int j = 0; j < g.size.y(); ++j)
      for (int i = 0; i < g.size.x(); ++i) {
        const Vec3 c = g.center(i, j, k);
        if (!map().config().workspace_W.contains(c)) continue;
        const auto truth = testing::truthInView(scene, intrinsics_, T, 1.5, c, g.voxel_size_m);
        const VoxelState s = map().state(c);
        switch (truth) {
          case TruthClass::kFree:
            ++decided;
            correct += s == VoxelState::kFree;
            break;
          case TruthClass::kOccupied:
            ++decided;
            correct += s == VoxelState::kOccupied;
            break;
          case TruthClass::kOccluded:
            ++decided;
            ++occluded;
            correct += s == VoxelState::kUnknown;
            occluded_unknown += s == VoxelState::kUnknown;
            break;
          default:
            break;
        }
      }
  ASSERT_GT(decided, 10000);
  EXPECT_GT(static_cast<double>(correct) / decided, 0.97) << correct << " / " << decided;
  ASSERT_GT(occluded, 1000);
  EXPECT_GT(static_cast<double>(occluded_unknown) / occluded, 0.99);
}

TEST_F(WorldMapTest, BoxShadowStaysUnknownAndIsMarkedShadowed) {
  const auto scene = test::boxScene();
  ASSERT_TRUE(map().integrate(testing::renderDepth(scene, intrinsics_, test::frontPose())));
  EXPECT_FALSE(scene.visibleFrom(test::kFrontEye, test::kTag));
  EXPECT_EQ(map().state(test::kTag), VoxelState::kUnknown);
  EXPECT_TRUE(map().shadowed(test::kTag));
  // In front of the box: free; its front face: occupied; beside it on the table: occupied.
  // (Coordinates are voxel centres, away from voxel boundaries.)
  EXPECT_EQ(map().state(Vec3(0.455, 0.005, 0.155)), VoxelState::kFree);
  EXPECT_EQ(map().state(Vec3(0.555, 0.005, 0.155)), VoxelState::kOccupied);
  EXPECT_EQ(map().state(Vec3(0.605, 0.305, 0.005)), VoxelState::kOccupied);
  // Free space in front of the box is not shadowed, and neither is unknown space nobody
  // looked at (behind the camera).
  EXPECT_FALSE(map().shadowed(Vec3(0.455, 0.005, 0.155)));
  EXPECT_EQ(map().state(Vec3(0.265, 0.005, 0.155)), VoxelState::kUnknown);
  EXPECT_FALSE(map().shadowed(Vec3(0.265, 0.005, 0.155)));
}

TEST_F(WorldMapTest, InvalidPixelsChangeNothing) {
  hw::RgbdFrame frame;
  frame.intrinsics = intrinsics_;
  frame.depth_m.assign(static_cast<std::size_t>(intrinsics_.width_px) * intrinsics_.height_px,
                       0.0f);
  frame.depth_m[10] = std::numeric_limits<float>::quiet_NaN();
  frame.depth_m[11] = 0.05f;  // below the D415's minimum range
  frame.T_W_C = test::frontPose();
  auto stats = map().integrate(frame);
  ASSERT_TRUE(stats.has_value());
  EXPECT_EQ(stats->pixels_invalid, intrinsics_.width_px * intrinsics_.height_px);
  EXPECT_EQ(stats->endpoint_voxels + stats->free_voxels, 0);
  EXPECT_EQ(map().counts().free + map().counts().occupied, 0);
}

TEST_F(WorldMapTest, MaxRangePixelsClearFreeSpaceOnly) {
  // Looking along +x from inside the workspace at nothing within range (depth 5 m).
  hw::RgbdFrame frame;
  frame.intrinsics = intrinsics_;
  frame.depth_m.assign(static_cast<std::size_t>(intrinsics_.width_px) * intrinsics_.height_px,
                       2.9f);
  const Vec3 eye(0.27, 0.0, 0.2);
  frame.T_W_C = testing::lookAt(eye, eye + Vec3::UnitX());
  auto stats = map().integrate(frame);
  ASSERT_TRUE(stats.has_value());
  EXPECT_EQ(stats->pixels_max_range, intrinsics_.width_px * intrinsics_.height_px);
  EXPECT_EQ(stats->endpoint_voxels, 0);
  EXPECT_EQ(map().counts().occupied, 0);
  EXPECT_EQ(map().state(Vec3(0.8, 0.0, 0.2)), VoxelState::kFree);
  EXPECT_EQ(map().state(Vec3(1.04, 0.0, 0.2)), VoxelState::kFree);          // 0.77 m < 1.5 m
  EXPECT_EQ(map().state(Vec3(0.8, 0.0, 0.2 + 0.3)), VoxelState::kUnknown);  // above the view
}

TEST_F(WorldMapTest, PixelStrideDownsamples) {
  MapConfig cfg;
  cfg.pixel_stride = 2;
  auto m = WorldMap::create(cfg);
  ASSERT_TRUE(m.has_value());
  auto stats = m->integrate(testing::renderDepth(test::boxScene(), intrinsics_, test::frontPose()));
  ASSERT_TRUE(stats.has_value());
  EXPECT_EQ(stats->pixels_used + stats->pixels_invalid + stats->pixels_max_range, 320 * 240);
  EXPECT_EQ(m->state(Vec3(0.555, 0.005, 0.155)), VoxelState::kOccupied);
}

TEST_F(WorldMapTest, ResetForgetsEverything) {
  ASSERT_TRUE(
      map().integrate(testing::renderDepth(test::boxScene(), intrinsics_, test::frontPose())));
  EXPECT_GT(map().counts().free, 0);
  map().reset();
  EXPECT_EQ(map().counts().free + map().counts().occupied, 0);
  EXPECT_FALSE(map().shadowed(test::kTag));
  EXPECT_EQ(map().framesIntegrated(), 0);
}

TEST_F(WorldMapTest, BadFramesGiveClearErrors) {
  auto frame = testing::renderDepth(test::boxScene(), intrinsics_, test::frontPose());
  auto wrong = frame;
  wrong.depth_m.resize(100);
  auto r = map().integrate(wrong);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message.find("depth image has 100 values, expected 640x480"),
            std::string::npos)
      << r.error().message;

  wrong = frame;
  wrong.rgb.assign(7, 0);
  r = map().integrate(wrong);
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("colour image has 7 bytes"), std::string::npos)
      << r.error().message;

  geometry::Pose nan_pose = test::frontPose();
  nan_pose.translation().x() = std::numeric_limits<double>::quiet_NaN();
  r = map().integrate(frame, nan_pose);
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("T_W_C is not finite"), std::string::npos) << r.error().message;

  geometry::Pose scaled = test::frontPose();
  scaled.linear() *= 2.0;
  r = map().integrate(frame, scaled);
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("not orthonormal"), std::string::npos) << r.error().message;

  wrong = frame;
  wrong.intrinsics.fx_px = -1.0;
  r = map().integrate(wrong);
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("focal"), std::string::npos) << r.error().message;

  // Nothing was integrated by the failed calls.
  EXPECT_EQ(map().framesIntegrated(), 0);
  EXPECT_EQ(map().counts().free, 0);
}

TEST(MapConfigTest, RejectsBadConfigs) {
  MapConfig cfg;
  cfg.voxel_size_m = 0.0;
  auto m = WorldMap::create(cfg);
  ASSERT_FALSE(m.has_value());
  EXPECT_NE(m.error().message.find("voxel_size_m"), std::string::npos) << m.error().message;

  cfg = {};
  cfg.workspace_W.max.x() = cfg.workspace_W.min.x();
  EXPECT_FALSE(WorldMap::create(cfg).has_value());

  cfg = {};
  cfg.region_max_height_m = -0.1;
  m = WorldMap::create(cfg);
  ASSERT_FALSE(m.has_value());
  EXPECT_NE(m.error().message.find("above the table"), std::string::npos) << m.error().message;

  cfg = {};
  cfg.voxel_size_m = 0.002;
  cfg.workspace_W.max = Vec3(5.0, 5.0, 5.0);
  m = WorldMap::create(cfg);
  ASSERT_FALSE(m.has_value());
  EXPECT_NE(m.error().message.find("larger voxels"), std::string::npos) << m.error().message;
}

}  // namespace
}  // namespace rfgrasp::mapping
