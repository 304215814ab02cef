#include "core/geometry/pose.hpp"

#include <gtest/gtest.h>

#include <random>

#include "core/geometry/top_down.hpp"

namespace rfgrasp::geometry {
namespace {

TEST(PoseTest, WrapAngleStaysInHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrapAngle(0.0), 0.0);
  EXPECT_DOUBLE_EQ(wrapAngle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrapAngle(-kPi), kPi);
  EXPECT_NEAR(wrapAngle(3.0 * kPi / 2.0), -kPi / 2.0, 1e-15);
  EXPECT_NEAR(wrapAngle(-5.0 * kPi / 2.0), -kPi / 2.0, 1e-14);
}

TEST(PoseTest, RpyMatchesUrdfConvention) {
  // URDF: roll about X first, then pitch about fixed Y, then yaw about fixed Z.
  const Mat3 R = rotationFromRpy({kPi / 2.0, 0.0, 0.0});
  EXPECT_TRUE(R.isApprox((Mat3() << 1, 0, 0, 0, 0, -1, 0, 1, 0).finished(), 1e-15));
  const Mat3 Y = rotationFromRpy({0.0, 0.0, kPi / 2.0});
  EXPECT_TRUE((Y * Vec3::UnitX()).isApprox(Vec3::UnitY(), 1e-15));
}

TEST(PoseTest, RpyRoundTripOverRandomRotations) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  std::uniform_real_distribution<double> up(-kPi / 2 + 1e-3, kPi / 2 - 1e-3);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 rpy(u(rng), up(rng), u(rng));
    const Mat3 R = rotationFromRpy(rpy);
    EXPECT_LT(rotationDistance(R, rotationFromRpy(rpyFromRotation(R))), 1e-12);
  }
}

TEST(PoseTest, PoseErrorMeasuresTranslationAndAngle) {
  const Pose A = poseFromXyzRpy({0, 0, 0}, {0, 0, 0});
  const Pose B = poseFromXyzRpy({0.3, 0.4, 0}, {0, 0, 0.25});
  const PoseError e = poseError(A, B);
  EXPECT_NEAR(e.translation_m, 0.5, 1e-15);
  EXPECT_NEAR(e.rotation_rad, 0.25, 1e-15);
}

TEST(PoseTest, InterpolatedPosesGoStraightAndTurnEvenly) {
  const Pose A = poseFromXyzRpy({0.1, 0.2, 0.3}, {0, 0, 0.2});
  const Pose B = poseFromXyzRpy({0.5, -0.2, 0.1}, {0, 0, 1.0});
  EXPECT_LT(poseError(interpolatePose(A, B, 0.0), A).rotation_rad, 1e-12);
  EXPECT_LT(poseError(interpolatePose(A, B, 1.0), B).translation_m, 1e-12);
  const PoseError a = poseError(A, interpolatePose(A, B, 0.25));
  EXPECT_NEAR(a.translation_m, 0.25 * (B.translation() - A.translation()).norm(), 1e-12);
  EXPECT_NEAR(a.rotation_rad, 0.2, 1e-12);  // a quarter of the 0.8 rad turn about z
}

TEST(PoseTest, AabbContainment) {
  const Aabb box{{0, 0, 0}, {1, 2, 3}};
  EXPECT_TRUE(box.valid());
  EXPECT_TRUE(box.contains({0.5, 1.0, 2.9}));
  EXPECT_FALSE(box.contains({0.5, 2.1, 1.0}));
  EXPECT_FALSE((Aabb{{0, 0, 0}, {0, 1, 1}}.valid()));
}

TEST(TopDownPoseTest, PointsDownAndTurnsAboutWorldZ) {
  for (double yaw : {-2.5, -0.4, 0.0, 1.0, 3.0}) {
    const Pose T = topDownPose(Vec3(0.5, -0.2, 0.3), yaw);
    EXPECT_TRUE(T.linear().col(2).isApprox(-Vec3::UnitZ(), 1e-12));
    EXPECT_TRUE(T.linear().col(0).isApprox(Vec3(std::cos(yaw), std::sin(yaw), 0), 1e-12));
    EXPECT_TRUE(T.translation().isApprox(Vec3(0.5, -0.2, 0.3)));
    EXPECT_NEAR(yawOf(T), yaw, 1e-12);
  }
}

TEST(GraspPoseTest, ALeanTipsTheToolsTopTheWayItsDocumentSays) {
  const Vec3 p(0.5, -0.2, 0.3);
  const double yaw = 0.7, a = 0.4;
  const Pose up = topDownPose(p, yaw);
  const Vec3 x = up.linear().col(0), y = up.linear().col(1);
  // The tool's top: a point up its axis from the tcp.
  const auto top = [&](const Lean& lean) -> Vec3 {
    return (backAlongTool(graspPose(p, yaw, lean), 0.1).translation() - p) / 0.1;
  };
  EXPECT_TRUE(top({}).isApprox(Vec3::UnitZ(), 1e-12));
  const Vec3 tilted = top({a, 0.0}), pitched = top({0.0, a});
  EXPECT_NEAR(tilted.dot(-x), std::sin(a), 1e-12);
  EXPECT_NEAR(tilted.dot(y), 0.0, 1e-12);
  EXPECT_NEAR(pitched.dot(y), std::sin(a), 1e-12);
  EXPECT_NEAR(pitched.dot(x), 0.0, 1e-12);
  EXPECT_NEAR(pitched.z(), std::cos(a), 1e-12);
  // The tcp stays where it was, and the closing direction stays level under a tilt.
  EXPECT_TRUE(graspPose(p, yaw, {a, a}).translation().isApprox(p));
  EXPECT_NEAR(graspPose(p, yaw, {a, 0.0}).linear().col(1).z(), 0.0, 1e-12);
  EXPECT_NEAR(yawOf(graspPose(p, yaw, {a, 0.0})), yaw, 1e-12);
  EXPECT_NEAR(leanAngle({a, 0.0}), a, 1e-12);
  EXPECT_NEAR(leanAngle({0.0, -a}), a, 1e-12);
  EXPECT_NEAR(leanAngle({a, a}), std::acos(top({a, a}).z()), 1e-12);
  EXPECT_GT(leanAngle({a, a}), a);
}

}  // namespace
}  // namespace rfgrasp::geometry
