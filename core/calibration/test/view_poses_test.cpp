#include "core/calibration/view_poses.hpp"

#include <gtest/gtest.h>

#include "core/robot/robot_model.hpp"

namespace rfgrasp::calibration {
namespace {

using geometry::degToRad;
using geometry::Pose;
using geometry::Vec3;

Pose boardAt(const Vec3& origin_W) {
  Pose T_W_T = Pose::Identity();
  T_W_T.linear() = Vec3(1.0, -1.0, -1.0).asDiagonal();
  T_W_T.translation() = origin_W;
  return T_W_T;
}

TEST(HandEyeCameraPoses, LookAtTheBoardCentreFromTheDistance) {
  const CharucoBoardSpec spec;
  const Pose T_W_T = boardAt(Vec3(0.5, 0.14, 0.003));
  const Vec3 center_W = T_W_T * boardCenter_T(spec);
  ViewPoseOptions options;
  options.count = 11;
  const std::vector<Pose> poses = handEyeCameraPoses(spec, T_W_T, options);
  ASSERT_EQ(poses.size(), 11u);
  // The first view straight on: the board frame's orientation.
  EXPECT_LT(geometry::rotationDistance(poses[0].linear(), T_W_T.linear()), 1e-12);
  double largest_tilt = 0.0;
  for (const Pose& T_W_C : poses) {
    const Vec3 to_center_C = T_W_C.inverse() * center_W;
    EXPECT_NEAR(to_center_C.x(), 0.0, 1e-9);
    EXPECT_NEAR(to_center_C.y(), 0.0, 1e-9);
    EXPECT_NEAR(to_center_C.z(), options.distance_m, 1e-9);
    const double tilt = std::acos(T_W_C.linear().col(2).dot(T_W_T.linear().col(2)));
    EXPECT_LE(tilt, options.max_tilt_rad + 1e-9);
    largest_tilt = std::max(largest_tilt, tilt);
  }
  EXPECT_NEAR(largest_tilt, options.max_tilt_rad, 1e-9);
}

class HandEyeViewsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto model = robot::RobotModel::loadFile(std::string(RFGRASP_SOURCE_DIR) +
                                             "/configs/robots/ur5e_cell.urdf");
    ASSERT_TRUE(model.has_value()) << model.error().message;
    model_.emplace(std::move(*model));
    home_ << geometry::kPi, -1.2, 1.0, -1.37, -1.57, 0.0;
  }
  std::optional<robot::RobotModel> model_;
  JointVector home_;
};

TEST_F(HandEyeViewsTest, JointsReachTheProposedCameraPoses) {
  const CharucoBoardSpec spec;
  auto plan = handEyeViews(*model_, spec, boardAt(Vec3(0.5, 0.14, 0.003)), home_);
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  EXPECT_EQ(plan->unreachable, 0);
  ASSERT_EQ(plan->views.size(), 12u);
  JointVector previous = home_;
  for (const HandEyeView& v : plan->views) {
    EXPECT_TRUE(model_->checkLimits(v.q).has_value());
    const geometry::PoseError e = geometry::poseError(model_->cameraPose(v.q), v.T_W_C);
    EXPECT_LT(e.translation_m, 1e-6);
    EXPECT_LT(e.rotation_rad, 1e-6);
    // One IK branch: no joint swings far between consecutive views.
    EXPECT_LT((v.q - previous).cwiseAbs().maxCoeff(), 1.5);
    previous = v.q;
  }
}

TEST_F(HandEyeViewsTest, BoardOutOfReachIsUnreachable) {
  auto plan = handEyeViews(*model_, CharucoBoardSpec{}, boardAt(Vec3(2.5, 0.0, 0.0)), home_);
  ASSERT_FALSE(plan.has_value());
  EXPECT_EQ(plan.error().code, ErrorCode::kUnreachable);
  EXPECT_NE(plan.error().message.find("only 0 of 12 hand-eye views are reachable"),
            std::string::npos)
      << plan.error().message;
}

TEST_F(HandEyeViewsTest, TooFewViewsAreInvalid) {
  ViewPoseOptions options;
  options.count = 2;
  auto plan =
      handEyeViews(*model_, CharucoBoardSpec{}, boardAt(Vec3(0.5, 0.0, 0.0)), home_, options);
  ASSERT_FALSE(plan.has_value());
  EXPECT_EQ(plan.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(plan.error().message.find("count must be at least 3"), std::string::npos);
}

}  // namespace
}  // namespace rfgrasp::calibration
