#include "core/mapping/testing/synthetic_scene.hpp"

#include <gtest/gtest.h>

namespace rfgrasp::mapping::testing {
namespace {

using geometry::Vec3;

TEST(SyntheticSceneTest, LookAtGivesOpticalFrame) {
  const auto T = lookAt(Vec3(0, 0, 1), Vec3(1, 0, 1));
  EXPECT_TRUE(T.linear().col(2).isApprox(Vec3::UnitX()));
  EXPECT_TRUE(T.linear().col(1).isApprox(-Vec3::UnitZ()));  // y down
  EXPECT_TRUE(T.linear().col(0).isApprox(-Vec3::UnitY()));  // x right
  EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-12);
  const auto down = lookAt(Vec3(0.6, 0, 0.7), Vec3(0.6, 0, 0));  // straight down: still rigid
  EXPECT_NEAR(down.linear().determinant(), 1.0, 1e-12);
}

TEST(SyntheticSceneTest, DepthOfTablePlaneIsExact) {
  SyntheticScene scene;
  hw::CameraIntrinsics in;
  const auto T = lookAt(Vec3(0.6, 0.0, 0.7), Vec3(0.6, 0.0, 0.0), Vec3::UnitX());
  const auto frame = renderDepth(scene, in, T);
  // Looking straight down at a plane: z-depth is 0.7 m at every pixel.
  for (std::size_t i = 0; i < frame.depth_m.size(); i += 997)
    EXPECT_NEAR(frame.depth_m[i], 0.7, 1e-6);
  scene.boxes.push_back({{0.55, -0.05, 0.0}, {0.65, 0.05, 0.2}});
  const auto with_box = renderDepth(scene, in, T);
  EXPECT_NEAR(with_box.depth_m[240 * 640 + 320], 0.5, 1e-6);
}

TEST(SyntheticSceneTest, GroundTruthClasses) {
  SyntheticScene scene;
  scene.boxes.push_back({{0.55, -0.05, 0.0}, {0.65, 0.05, 0.2}});
  hw::CameraIntrinsics in;
  const auto T = lookAt(Vec3(0.6, 0.0, 0.7), Vec3(0.6, 0.0, 0.0), Vec3::UnitX());
  EXPECT_EQ(truthInView(scene, in, T, 1.5, Vec3(0.6, 0.0, 0.4), 0.01), TruthClass::kFree);
  EXPECT_EQ(truthInView(scene, in, T, 1.5, Vec3(0.6, 0.0, 0.197), 0.01), TruthClass::kOccupied);
  EXPECT_EQ(truthInView(scene, in, T, 1.5, Vec3(0.6, 0.0, 0.1), 0.01), TruthClass::kOccluded);
  EXPECT_EQ(truthInView(scene, in, T, 1.5, Vec3(0.6, 0.0, 0.8), 0.01), TruthClass::kOutsideView);
  EXPECT_NEAR(distanceToBox(Vec3(0.5, 0.0, 0.1), scene.boxes[0]), 0.05, 1e-12);
  EXPECT_EQ(distanceToBox(Vec3(0.6, 0.0, 0.1), scene.boxes[0]), 0.0);
  EXPECT_FALSE(scene.visibleFrom(Vec3(0.6, 0.0, 0.7), Vec3(0.6, 0.0, 0.1)));
  EXPECT_TRUE(scene.visibleFrom(Vec3(0.6, 0.0, 0.7), Vec3(0.3, 0.0, 0.1)));
}

}  // namespace
}  // namespace rfgrasp::mapping::testing
