#include <gtest/gtest.h>

#include <algorithm>

#include "core/mapping/test/scenes.hpp"
#include "core/mapping/world_map.hpp"

namespace rfgrasp::mapping {
namespace {

using geometry::Vec3;

class ClearanceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto m = WorldMap::create(MapConfig{});
    ASSERT_TRUE(m.has_value()) << m.error().message;
    map_.emplace(std::move(*m));
    ASSERT_TRUE(map_->integrate(testing::renderDepth(scene_, intrinsics_, test::frontPose())));
    clearance_ = map_->clearance();
  }
  /// Exact distance to the surfaces the front camera saw: the box and the table top.
  double truth(const Vec3& p) const {
    return std::min(testing::distanceToBox(p, scene_.boxes[0]), p.z() - scene_.table_height_m);
  }

  testing::SyntheticScene scene_ = test::boxScene();
  hw::CameraIntrinsics intrinsics_;
  std::optional<WorldMap> map_;
  std::shared_ptr<const belief::ClearanceQuery> clearance_;
};

TEST_F(ClearanceTest, MatchesAnalyticDistanceWithinAVoxel) {
  const auto& box = scene_.boxes[0];
  const std::vector<Vec3> points{
      {box.min.x() - 0.03, 0.0, 0.15},
      {box.min.x() - 0.07, 0.05, 0.18},
      {box.min.x() - 0.10, -0.1, 0.2},
      {0.60, 0.0, box.max.z() + 0.02},
      {0.58, 0.1, box.max.z() + 0.06},
      {0.62, -0.05, box.max.z() + 0.11},
      {0.50, 0.0, 0.05},
      {0.52, 0.15, 0.08},
  };
  for (const auto& p : points) {
    // The occupied voxel holding a surface point may reach up to one voxel past the surface
    // toward p, never further; and the surfaces were seen, so d is not larger than the truth
    // by more than rounding.
    const double d = clearance_->distance(p);
    EXPECT_GE(d, truth(p) - 0.01 - 1e-6) << p.transpose();
    EXPECT_LE(d, truth(p) + 1e-6) << p.transpose();
  }
}

TEST_F(ClearanceTest, GradientPointsAwayFromTheNearestSurface) {
  const auto& box = scene_.boxes[0];
  Vec3 g;
  clearance_->distance(Vec3(box.min.x() - 0.05, 0.0, 0.15), &g);
  EXPECT_GT(g.dot(-Vec3::UnitX()), 0.9) << g.transpose();
  EXPECT_NEAR(g.norm(), 1.0, 1e-9);
  clearance_->distance(Vec3(0.60, 0.0, box.max.z() + 0.05), &g);
  EXPECT_GT(g.dot(Vec3::UnitZ()), 0.9) << g.transpose();
  // The gradient agrees with a central difference of the distance away from cell boundaries.
  const Vec3 p(box.min.x() - 0.0525, 0.0025, 0.1525);
  clearance_->distance(p, &g);
  const double h = 1e-4;
  const double fd =
      (clearance_->distance(p + Vec3(h, 0, 0)) - clearance_->distance(p - Vec3(h, 0, 0))) / (2 * h);
  EXPECT_NEAR(g.x(), fd, 1e-6);
}

TEST_F(ClearanceTest, ClampsFarFromEverything) {
  Vec3 g = Vec3::Ones();
  // High above the map box and far outside it: clamped, zero gradient.
  EXPECT_DOUBLE_EQ(clearance_->distance(Vec3(0.6, 0.0, 0.9), &g), clearance_->maxDistance());
  EXPECT_EQ(g, Vec3::Zero());
  EXPECT_DOUBLE_EQ(clearance_->distance(Vec3(3.0, 3.0, 3.0), &g), clearance_->maxDistance());
  EXPECT_DOUBLE_EQ(clearance_->maxDistance(), 0.15);
  // Inside an occupied voxel: 0.
  const Vec3 in_face(scene_.boxes[0].min.x() + 0.001, 0.005, 0.155);
  EXPECT_NEAR(clearance_->distance(in_face), 0.0, 1e-12);
}

TEST_F(ClearanceTest, SameCopyWhileNothingChanged) {
  EXPECT_EQ(map_->clearance().get(), clearance_.get());
  const auto occ = map_->occlusion();
  EXPECT_EQ(map_->occlusion().get(), occ.get());
  ASSERT_TRUE(map_->integrate(testing::renderDepth(scene_, intrinsics_, test::sidePose())));
  EXPECT_NE(map_->clearance().get(), clearance_.get());
  EXPECT_NE(map_->occlusion().get(), occ.get());
}

TEST_F(ClearanceTest, FrozenCopyIgnoresLaterFrames) {
  const Vec3 p(0.70, 0.0, 0.10);  // behind the box: unknown, so far from what was seen
  const double before = clearance_->distance(p);
  ASSERT_TRUE(map_->integrate(testing::renderDepth(scene_, intrinsics_, test::sidePose())));
  EXPECT_EQ(clearance_->distance(p), before);
  const double after = map_->clearance()->distance(p);
  EXPECT_LE(after, before);  // the side view saw the box's back face and the table behind it
  EXPECT_NEAR(after, truth(p), 0.01);
}

}  // namespace
}  // namespace rfgrasp::mapping
