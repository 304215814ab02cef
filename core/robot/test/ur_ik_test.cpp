#include <gtest/gtest.h>

#include <fstream>
#include <optional>
#include <random>
#include <sstream>

#include "core/geometry/top_down.hpp"
#include "core/robot/robot_model.hpp"
#include "core/robot/test/robot_test_support.hpp"

namespace rfgrasp::robot {
namespace {

using geometry::kPi;
using geometry::Pose;
using geometry::poseError;
using geometry::Vec3;

class UrIkTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // A base pose off the origin, so that the world/base frames are exercised too.
    model_.setBasePose(geometry::poseFromXyzRpy({0.05, -0.1, 0.02}, {0.0, 0.0, 0.4}));
  }
  JointVector randomConfiguration(std::mt19937_64& rng) const {
    JointVector q;
    for (int j = 0; j < kArmDof; ++j) {
      std::uniform_real_distribution<double> u(model_.limits().lower_rad[j],
                                               model_.limits().upper_rad[j]);
      q[j] = u(rng);
    }
    return q;
  }
  RobotModel model_ = test::loadCellModel();
};

// IK(FK(q)) over 10,000 seeded random configurations: every solution reproduces the pose to
// 1e-9, and the solution nearest to q is q itself (up to 2*pi within limits) away from the
// wrist singularity.
TEST_F(UrIkTest, RoundTripOverRandomConfigurations) {
  std::mt19937_64 rng(20261213);
  double worst_t = 0.0, worst_r = 0.0;
  int recovered = 0, regular = 0;
  for (int i = 0; i < 10000; ++i) {
    const JointVector q = randomConfiguration(rng);
    const Pose T = model_.tcpPose(q);
    auto sols = model_.inverseKinematics(T);
    ASSERT_TRUE(sols) << sols.error().message;
    ASSERT_LE(sols->size(), 8u);
    for (const JointVector& s : *sols) {
      EXPECT_TRUE(model_.checkLimits(s));
      const auto e = poseError(T, model_.tcpPose(s));
      worst_t = std::max(worst_t, e.translation_m);
      worst_r = std::max(worst_r, e.rotation_rad);
    }
    auto nearest = model_.inverseKinematicsNearest(T, q);
    ASSERT_TRUE(nearest);
    const auto e = poseError(T, model_.tcpPose(*nearest));
    worst_t = std::max(worst_t, e.translation_m);
    worst_r = std::max(worst_r, e.rotation_rad);
    if (std::abs(std::sin(q[4])) > 1e-3) {
      ++regular;
      if ((*nearest - q).cwiseAbs().maxCoeff() < 1e-7) ++recovered;
    }
  }
  EXPECT_LT(worst_t, 1e-9);
  EXPECT_LT(worst_r, 1e-9);
  EXPECT_EQ(recovered, regular);
}

TEST_F(UrIkTest, GenericPoseHasEightSolutions) {
  JointVector q;
  q << 0.3, -1.2, 1.4, -1.6, -1.3, 0.5;
  auto sols = model_.inverseKinematics(model_.tcpPose(q));
  ASSERT_TRUE(sols);
  EXPECT_EQ(sols->size(), 8u);
}

TEST_F(UrIkTest, NearestPicksTheSeedsBranch) {
  JointVector q;
  q << -0.4, -2.0, 1.1, -0.7, 1.2, -2.5;
  JointVector seed = q;
  seed += JointVector::Constant(0.05);
  auto nearest = model_.inverseKinematicsNearest(model_.tcpPose(q), seed);
  ASSERT_TRUE(nearest);
  EXPECT_LT((*nearest - q).cwiseAbs().maxCoeff(), 1e-9);
  // A seed one turn away on joint 6 gets the solution one turn away too.
  seed[5] += 2 * kPi;
  nearest = model_.inverseKinematicsNearest(model_.tcpPose(q), seed);
  ASSERT_TRUE(nearest);
  EXPECT_NEAR((*nearest)[5], q[5] + 2 * kPi, 1e-9);
}

// The case of a tool turned on toward its joint limit: the seed's branch needs the last joint
// past its limit, and only its equivalent a turn back lies within; that is still preferred to
// another branch, whose arm joints lie far from the seed's (a joint move there would sweep the
// arm across the cell).
TEST_F(UrIkTest, NearestKeepsTheArmsBranchWhereOnlyTheToolMustTurnBack) {
  JointVector seed;
  seed << 2.92, -1.71, 1.33, -1.19, -1.57, -4.93;
  JointVector q = seed;
  q[5] -= kPi / 2;  // -6.50: past the -2 pi limit
  ASSERT_LT(q[5], model_.limits().lower_rad[5]);
  auto nearest = model_.inverseKinematicsNearest(model_.tcpPose(q), seed);
  ASSERT_TRUE(nearest);
  EXPECT_LT(((*nearest).head<5>() - seed.head<5>()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR((*nearest)[5], q[5] + 2 * kPi, 1e-9);
}

TEST_F(UrIkTest, WristSingularityStillSolves) {
  JointVector q;
  q << 0.2, -1.0, 1.0, -1.5, 0.0, 0.7;  // q5 = 0: joints 4 and 6 aligned
  const Pose T = model_.tcpPose(q);
  auto nearest = model_.inverseKinematicsNearest(T, q);
  ASSERT_TRUE(nearest);
  const auto e = poseError(T, model_.tcpPose(*nearest));
  EXPECT_LT(e.translation_m, 1e-9);
  EXPECT_LT(e.rotation_rad, 1e-9);
}

TEST_F(UrIkTest, OutOfReachIsAnErrorValue) {
  Pose far = model_.basePose() * geometry::poseFromXyzRpy({1.5, 0.0, 0.3}, {kPi, 0, 0});
  auto r = model_.inverseKinematics(far);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kUnreachable);
  EXPECT_NE(r.error().message.find("reach"), std::string::npos) << r.error().message;
  auto n = model_.inverseKinematicsNearest(far, JointVector::Zero());
  ASSERT_FALSE(n);
  EXPECT_EQ(n.error().code, ErrorCode::kUnreachable);
}

TEST_F(UrIkTest, TooCloseToBaseAxisIsUnreachable) {
  // The wrist centre on the base axis is inside the shoulder offset cylinder.
  Pose T = model_.basePose() * geometry::poseFromXyzRpy({0.0, 0.0, 0.5}, {kPi, 0, 0});
  T = T * model_.flangeToTcp();  // flange pointing down at the axis: wrist centre on it
  auto r = model_.inverseKinematics(T);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kUnreachable);
}

// With the elbow restricted to [0, pi], only the four elbow-positive branches remain.
// Near full stretch the elbow-up and elbow-down solutions of a pose lie a few tenths of a
// radian apart in every joint, and the one nearest a stretched arm can be either: 1 cm below
// the highest point the arm reaches 0.72 m out, it is the other side. Keeping the elbow's side
// takes that side's nearest solution, whichever is nearest overall.
TEST(UrIkElbowTest, NearestOnTheElbowsSideKeepsTheSide) {
  const RobotModel model = test::loadCellModel();
  const Pose T = geometry::topDownPose(Vec3(0.719, 0.017, 0.445), 0.0);
  auto all = model.inverseKinematics(T);
  ASSERT_TRUE(all);
  std::optional<JointVector> down;
  for (const JointVector& q : *all) {
    if (q[2] < 0.0 && q[1] > -kPi && q[1] < 0.0) down = q;  // elbow down, upper arm up
  }
  ASSERT_TRUE(down.has_value());
  auto nearest = model.inverseKinematicsNearest(T, *down);
  ASSERT_TRUE(nearest);
  EXPECT_LT((*nearest)[2], 0.0);
  const auto up = RobotModel::ElbowSide::kPositive;
  auto kept = model.inverseKinematicsNearest(T, *down, up);
  ASSERT_TRUE(kept);
  EXPECT_GT((*kept)[2], 0.0);
  EXPECT_LT(((*kept) - *down).head<5>().cwiseAbs().maxCoeff(), 1.0) << "another branch";
  const auto e = poseError(model.tcpPose(*kept), T);
  EXPECT_LT(e.translation_m, 1e-9);
  EXPECT_LT(e.rotation_rad, 1e-9);
  // The seed's own side, asked for, is the plain nearest.
  auto same = model.inverseKinematicsNearest(T, *down, RobotModel::ElbowSide::kNegative);
  ASSERT_TRUE(same);
  EXPECT_LT((*same - *nearest).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(UrIkLimitsTest, JointLimitsRemoveSolutions) {
  std::ifstream in(test::cellUrdfPath());
  std::stringstream ss;
  ss << in.rdbuf();
  std::string xml = ss.str();
  const std::string elbow_lower = "lower=\"-3.141592653589793\" upper=\"3.141592653589793\"";
  const auto at = xml.find(elbow_lower);
  ASSERT_NE(at, std::string::npos);
  xml.replace(at, elbow_lower.size(), "lower=\"0\" upper=\"3.141592653589793\"");
  auto model = RobotModel::loadString(xml, "elbow-up.urdf");
  ASSERT_TRUE(model) << model.error().message;
  JointVector q;
  q << 0.3, -1.2, 1.4, -1.6, -1.3, 0.5;
  const auto sols = model->inverseKinematics(model->tcpPose(q));
  ASSERT_TRUE(sols);
  EXPECT_EQ(sols->size(), 4u);
  for (const JointVector& s : *sols) EXPECT_GE(s[2], 0.0);
  // A pose reachable only elbow-down is now out of the limits, with a message saying so.
  q[2] = -1.4;
  const auto none = model->inverseKinematicsNearest(model->tcpPose(q), q);
  if (!none) {
    EXPECT_EQ(none.error().code, ErrorCode::kUnreachable);
  } else {
    EXPECT_GE((*none)[2], 0.0);
  }
}

}  // namespace
}  // namespace rfgrasp::robot
