#include "core/hw/trajectory.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace rfgrasp::hw {
namespace {

JointTrajectory twoPoint(const JointVector& a, const JointVector& b, double t) {
  return JointTrajectory{{{a, 0.0}, {b, t}}};
}

TEST(TrajectoryTest, AcceptsTrajectoryWithinLimits) {
  JointLimits limits;
  JointVector b = JointVector::Constant(0.5);
  EXPECT_TRUE(checkTrajectory(twoPoint(JointVector::Zero(), b, 1.0), limits).has_value());
}

TEST(TrajectoryTest, SegmentDurationIsSetByTheSlowestJointOrTheMinimum) {
  JointLimits limits;  // pi rad/s each
  limits.velocity_rad_s[2] = 1.0;
  JointVector b = JointVector::Zero();
  b[0] = 0.6;   // 0.6 / (0.5 pi) = 0.38 s
  b[2] = -0.3;  // 0.3 / 0.5 = 0.6 s: the slowest
  EXPECT_NEAR(segmentDuration(JointVector::Zero(), b, limits, 0.5, 0.04), 0.6, 1e-12);
  EXPECT_NEAR(segmentDuration(JointVector::Zero(), b * 0.01, limits, 0.5, 0.04), 0.04, 1e-12);
  EXPECT_TRUE(checkTrajectory(twoPoint(JointVector::Zero(), b, 0.6), limits).has_value());
}

TEST(TrajectoryTest, RejectsTooFewPoints) {
  auto r = checkTrajectory(JointTrajectory{{{JointVector::Zero(), 0.0}}}, JointLimits{});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("1 point"), std::string::npos);
}

TEST(TrajectoryTest, RejectsPositionOutsideLimitsNamingJoint) {
  JointLimits limits;
  limits.upper_rad[2] = 1.0;
  JointVector b = JointVector::Zero();
  b[2] = 1.5;
  auto r = checkTrajectory(twoPoint(JointVector::Zero(), b, 10.0), limits);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("waypoint 1 joint 3"), std::string::npos) << r.error().message;
}

TEST(TrajectoryTest, RejectsExcessVelocity) {
  JointLimits limits;
  JointVector b = JointVector::Zero();
  b[0] = 1.0;
  auto r = checkTrajectory(twoPoint(JointVector::Zero(), b, 0.1), limits);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("joint 1 at 10.0000 rad/s"), std::string::npos)
      << r.error().message;
}

TEST(TrajectoryTest, RejectsNonIncreasingTimes) {
  JointTrajectory t{
      {{JointVector::Zero(), 0.0}, {JointVector::Zero(), 0.5}, {JointVector::Zero(), 0.5}}};
  auto r = checkTrajectory(t, JointLimits{});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("times must increase"), std::string::npos);
}

TEST(TrajectoryTest, TimeParameterizedMotionRespectsLimits) {
  JointLimits limits;
  JointVector from = JointVector::Zero();
  JointVector to;
  to << 1.0, -0.5, 2.0, 0.1, 0.0, -3.0;
  for (double fraction : {0.25, 0.5, 1.0}) {
    const JointTrajectory t = timeParameterize(from, to, limits, fraction, 50);
    EXPECT_TRUE(checkTrajectory(t, limits).has_value());
    EXPECT_TRUE(t.points.back().q.isApprox(to, 1e-12));
    EXPECT_TRUE(t.points.front().q.isApprox(from, 1e-12));
    // The longest move (3 rad, joint 6) sets the duration through its velocity bound 4d/(3v)
    // or its acceleration bound sqrt(16d/(3a)), whichever is longer.
    const double v = fraction * limits.velocity_rad_s[5];
    const double a = fraction * limits.acceleration_rad_s2[5];
    EXPECT_NEAR(trajectoryDuration(t),
                std::max(4.0 * 3.0 / (3.0 * v), std::sqrt(16.0 * 3.0 / (3.0 * a))), 1e-9);
  }
}

TEST(TrajectoryTest, SampleInterpolatesLinearly) {
  JointVector b = JointVector::Constant(2.0);
  const JointTrajectory t = twoPoint(JointVector::Zero(), b, 2.0);
  EXPECT_TRUE(sampleTrajectory(t, 0.5).isApprox(JointVector::Constant(0.5)));
  EXPECT_TRUE(sampleTrajectory(t, 5.0).isApprox(b));
  EXPECT_TRUE(sampleTrajectory(t, -1.0).isApprox(JointVector::Zero()));
}

}  // namespace
}  // namespace rfgrasp::hw
