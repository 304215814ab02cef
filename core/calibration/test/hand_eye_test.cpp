#include "core/calibration/hand_eye.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <optional>
#include <random>

#include "core/calibration/board_detection.hpp"
#include "core/calibration/test/rendered_board.hpp"
#include "core/calibration/view_poses.hpp"
#include "core/robot/robot_model.hpp"

namespace rfgrasp::calibration {
namespace {

using geometry::degToRad;
using geometry::Pose;
using geometry::Vec3;

Pose rotation(double angle_rad, const Vec3& axis) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  return T;
}

// Exact samples for flange poses: the board fixed at T_B_T, seen through T_F_C.
std::vector<HandEyeSample> exactSamples(const std::vector<Pose>& flange, const Pose& T_F_C,
                                        const Pose& T_B_T) {
  std::vector<HandEyeSample> samples;
  for (const Pose& T_B_F : flange) samples.push_back({T_B_F, (T_B_F * T_F_C).inverse() * T_B_T});
  return samples;
}

Pose aMount() { return geometry::poseFromXyzRpy(Vec3(0.01, -0.08, 0.03), Vec3(0.1, -0.05, -1.5)); }

Pose aBoard() { return geometry::poseFromXyzRpy(Vec3(0.6, 0.05, 0.0), Vec3(3.1, 0.02, 0.3)); }

Pose flangeAbove(double x, double y, double z, const Vec3& rpy) {
  return geometry::poseFromXyzRpy(Vec3(x, y, z), Vec3(geometry::kPi, 0.0, 0.0) + rpy);
}

TEST(SolveHandEye, ExactSamplesGiveTheExactMount) {
  std::vector<Pose> flange;
  for (int i = 0; i < 8; ++i) {
    const double a = 0.3 * (i % 3 - 1), b = 0.25 * ((i / 3) % 3 - 1), c = 0.4 * (i % 2);
    flange.push_back(flangeAbove(0.5 + 0.02 * i, -0.05 * (i % 4), 0.5, Vec3(a, b, c)));
  }
  auto result = solveHandEye(exactSamples(flange, aMount(), aBoard()));
  ASSERT_TRUE(result.has_value()) << result.error().message;
  const geometry::PoseError e = geometry::poseError(result->T_F_C, aMount());
  EXPECT_LT(e.translation_m, 1e-6);
  EXPECT_LT(e.rotation_rad, 1e-6);
  EXPECT_LT(result->residual_m, 1e-6);
  EXPECT_LT(result->residual_rad, 1e-6);
  EXPECT_LT(geometry::poseError(result->T_B_T, aBoard()).translation_m, 1e-6);
  EXPECT_EQ(result->sample_error_m.size(), 8u);
}

TEST(SolveHandEye, TwoSamplesAreTooFew) {
  const std::vector<Pose> flange = {flangeAbove(0.5, 0.0, 0.5, Vec3::Zero()),
                                    flangeAbove(0.5, 0.1, 0.5, Vec3(0.3, 0.3, 0.0))};
  auto result = solveHandEye(exactSamples(flange, aMount(), aBoard()));
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(result.error().message.find("at least 3 views of the board (got 2)"), std::string::npos)
      << result.error().message;
}

TEST(SolveHandEye, RotationsAboutOneAxisAreDegenerate) {
  std::vector<Pose> flange;
  for (int i = 0; i < 6; ++i) {
    flange.push_back(flangeAbove(0.5, 0.03 * i, 0.5, Vec3::Zero()) *
                     rotation(degToRad(15.0 * i), Vec3::UnitZ()));
  }
  auto result = solveHandEye(exactSamples(flange, aMount(), aBoard()));
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(result.error().message.find("every rotation between them is about one axis"),
            std::string::npos)
      << result.error().message;
  EXPECT_NE(result.error().message.find("The poses must rotate the wrist about at least two "
                                        "different axes by at least ~10 degrees"),
            std::string::npos)
      << result.error().message;
}

TEST(SolveHandEye, SmallRotationsAreDegenerate) {
  std::vector<Pose> flange;
  for (int i = 0; i < 6; ++i) {
    flange.push_back(flangeAbove(0.5 + 0.02 * i, 0.0, 0.5,
                                 Vec3(degToRad(2.0) * (i % 2), degToRad(2.0) * (i % 3), 0.0)));
  }
  auto result = solveHandEye(exactSamples(flange, aMount(), aBoard()));
  ASSERT_FALSE(result.has_value());
  EXPECT_NE(result.error().message.find("the largest rotation between two of them is 4 degrees"),
            std::string::npos)
      << result.error().message;
}

TEST(SolveHandEye, NonRigidPoseIsRejected) {
  std::vector<Pose> flange;
  for (int i = 0; i < 4; ++i)
    flange.push_back(flangeAbove(0.5, 0.0, 0.5, Vec3(0.3 * i, 0.2 * (i % 2), 0)));
  auto samples = exactSamples(flange, aMount(), aBoard());
  samples[2].T_C_T.linear() *= 1.01;
  auto result = solveHandEye(samples);
  ASSERT_FALSE(result.has_value());
  EXPECT_NE(result.error().message.find("sample 2: a pose is not a rigid transform"),
            std::string::npos)
      << result.error().message;
}

// The whole chain on the simulated cell: views planned with the URDF's nominal camera mount,
// rendered from the true (offset) mount, detected, solved.
class RenderedHandEyeTest : public ::testing::Test {
 protected:
  struct Data {
    std::vector<HandEyeSample> samples;
    Pose true_T_F_C;
    Pose nominal_T_F_C;
  };

  // Rendering and detecting the views once serves every test of the suite.
  static void SetUpTestSuite() {
    auto model = robot::RobotModel::loadFile(std::string(RFGRASP_SOURCE_DIR) +
                                             "/configs/robots/ur5e_cell.urdf");
    ASSERT_TRUE(model.has_value()) << model.error().message;
    Data data;
    data.nominal_T_F_C = model->flangeToCamera();
    // The mount as built: a few mm and about a degree off the drawing.
    data.true_T_F_C = data.nominal_T_F_C *
                      geometry::poseFromXyzRpy(Vec3(0.003, -0.004, 0.005),
                                               Vec3(degToRad(1.2), degToRad(-0.8), degToRad(1.5)));
    const CharucoBoardSpec spec;
    Pose T_W_T = Pose::Identity();
    T_W_T.linear() = Vec3(1.0, -1.0, -1.0).asDiagonal();
    T_W_T.translation() = Vec3(0.5, 0.14, 0.00315);
    JointVector home;
    home << geometry::kPi, -1.2, 1.0, -1.37, -1.57, 0.0;
    auto plan = handEyeViews(*model, spec, T_W_T, home);
    ASSERT_TRUE(plan.has_value()) << plan.error().message;
    EXPECT_EQ(plan->unreachable, 0);
    auto board = testing::RenderedBoard::create(spec, T_W_T);
    ASSERT_TRUE(board.has_value()) << board.error().message;
    std::uint64_t seed = 500;
    const hw::CameraIntrinsics K;
    for (const HandEyeView& view : plan->views) {
      const Pose T_W_F = model->flangePose(view.q);  // the base is the world here
      auto obs = detectBoard(board->render(T_W_F * data.true_T_F_C, K, seed++), K, spec);
      ASSERT_TRUE(obs.has_value()) << obs.error().message;
      data.samples.push_back({T_W_F, obs->T_C_T});
    }
    data_ = std::move(data);
  }
  static void TearDownTestSuite() { data_.reset(); }

  void SetUp() override { ASSERT_TRUE(data_.has_value()) << "the suite's set-up failed"; }

  static inline std::optional<Data> data_;
};

TEST_F(RenderedHandEyeTest, RecoversTheMount) {
  ASSERT_GE(data_->samples.size(), 10u);
  auto result = solveHandEye(data_->samples);
  ASSERT_TRUE(result.has_value()) << result.error().message;
  const geometry::PoseError e = geometry::poseError(result->T_F_C, data_->true_T_F_C);
  RecordProperty("error_mm", std::to_string(1e3 * e.translation_m));
  RecordProperty("error_deg", std::to_string(geometry::radToDeg(e.rotation_rad)));
  EXPECT_LT(e.translation_m, 0.002);
  EXPECT_LT(e.rotation_rad, degToRad(0.3));
  EXPECT_LT(result->residual_m, 0.002);
  EXPECT_LT(result->residual_rad, degToRad(0.3));
}

TEST_F(RenderedHandEyeTest, TheNominalMountExplainsTheViewsWorse) {
  auto solved = solveHandEye(data_->samples);
  ASSERT_TRUE(solved.has_value());
  const HandEyeResult nominal = handEyeResidual(data_->samples, data_->nominal_T_F_C);
  EXPECT_GT(nominal.residual_m, 2.0 * solved->residual_m);
  EXPECT_GT(nominal.residual_rad, 2.0 * solved->residual_rad);
}

TEST_F(RenderedHandEyeTest, MethodsAgreeOnRenderedViews) {
  const std::pair<HandEyeMethod, const char*> methods[] = {
      {HandEyeMethod::kTsai, "tsai"},
      {HandEyeMethod::kPark, "park"},
      {HandEyeMethod::kHoraud, "horaud"},
      {HandEyeMethod::kAndreff, "andreff"},
      {HandEyeMethod::kDaniilidis, "daniilidis"}};
  for (const auto& [method, name] : methods) {
    HandEyeOptions options;
    options.method = method;
    auto result = solveHandEye(data_->samples, options);
    if (method == HandEyeMethod::kAndreff && !result.has_value()) {
      // OpenCV 4.6's Andreff solver fails on these views (its linear rotation estimate is
      // singular); the failure must come back as an error, not an exception.
      EXPECT_EQ(result.error().code, ErrorCode::kInternal);
      std::printf("  %-10s failed: %s\n", name, result.error().message.c_str());
      continue;
    }
    ASSERT_TRUE(result.has_value()) << name << ": " << result.error().message;
    const geometry::PoseError e = geometry::poseError(result->T_F_C, data_->true_T_F_C);
    std::printf("  %-10s error %.3f mm %.4f deg, residual %.3f mm %.4f deg\n", name,
                1e3 * e.translation_m, geometry::radToDeg(e.rotation_rad), 1e3 * result->residual_m,
                geometry::radToDeg(result->residual_rad));
    EXPECT_LT(e.translation_m, 0.003) << name;
    EXPECT_LT(e.rotation_rad, degToRad(0.5)) << name;
  }
}

}  // namespace
}  // namespace rfgrasp::calibration
