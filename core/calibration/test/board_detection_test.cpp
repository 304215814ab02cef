#include "core/calibration/board_detection.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "core/calibration/test/rendered_board.hpp"
#include "core/calibration/view_poses.hpp"

namespace rfgrasp::calibration {
namespace {

using geometry::Pose;
using geometry::Vec3;

// The board face up on the table, its x along the world's x: T's z (into the board) points
// down, so its y points along the world's -y. The plate's back rests on the table.
Pose boardOnTable(const CharucoBoardSpec& spec, const Vec3& center_W) {
  Pose T_W_T = Pose::Identity();
  T_W_T.linear() = Vec3(1.0, -1.0, -1.0).asDiagonal();
  T_W_T.translation() = center_W + Vec3(0.0, 0.0, 0.00315) - T_W_T.linear() * boardCenter_T(spec);
  return T_W_T;
}

class BoardDetectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    T_W_T_ = boardOnTable(spec_, Vec3(0.6, 0.0, 0.0));
    auto board = testing::RenderedBoard::create(spec_, T_W_T_);
    ASSERT_TRUE(board.has_value()) << board.error().message;
    board_.emplace(std::move(*board));
  }

  CharucoBoardSpec spec_;
  hw::CameraIntrinsics K_;  // the D415's colour stream at 640 x 480
  Pose T_W_T_;
  std::optional<testing::RenderedBoard> board_;
};

TEST_F(BoardDetectionTest, StraightOnGivesTheKnownPose) {
  // The camera 0.45 m above the board's centre, image x along the board's x: T_C_T is then a
  // pure translation if the board frame is OpenCV's (origin at the print's top left, y down).
  Pose T_T_C = Pose::Identity();
  T_T_C.translation() = boardCenter_T(spec_) - Vec3(0.0, 0.0, 0.45);
  const Pose T_W_C = T_W_T_ * T_T_C;
  const hw::RgbdFrame frame = board_->render(T_W_C, K_, 11);
  auto obs = detectBoard(frame, K_, spec_);
  ASSERT_TRUE(obs.has_value()) << obs.error().message;
  EXPECT_EQ(obs->markers, markerCount(spec_));
  EXPECT_EQ(obs->corners, cornerCount(spec_));
  EXPECT_LT(obs->reprojection_rms_px, 0.3);
  const geometry::PoseError e = geometry::poseError(obs->T_C_T, T_W_C.inverse() * T_W_T_);
  RecordProperty("error_mm", std::to_string(1e3 * e.translation_m));
  RecordProperty("error_deg", std::to_string(geometry::radToDeg(e.rotation_rad)));
  RecordProperty("rms_px", std::to_string(obs->reprojection_rms_px));
  EXPECT_LT(e.translation_m, 0.001);
  EXPECT_LT(e.rotation_rad, geometry::degToRad(0.5));
}

TEST_F(BoardDetectionTest, TiltedAndTurnedViewsGiveTheKnownPose) {
  double worst_m = 0.0, worst_rad = 0.0;
  std::uint64_t seed = 100;
  for (const Pose& T_W_C : handEyeCameraPoses(spec_, T_W_T_)) {
    const hw::RgbdFrame frame = board_->render(T_W_C, K_, seed++);
    auto obs = detectBoard(frame, K_, spec_);
    ASSERT_TRUE(obs.has_value()) << obs.error().message;
    EXPECT_GE(obs->corners, 20);
    EXPECT_LT(obs->reprojection_rms_px, 0.5);
    const geometry::PoseError e = geometry::poseError(obs->T_C_T, T_W_C.inverse() * T_W_T_);
    worst_m = std::max(worst_m, e.translation_m);
    worst_rad = std::max(worst_rad, e.rotation_rad);
  }
  RecordProperty("worst_error_mm", std::to_string(1e3 * worst_m));
  RecordProperty("worst_error_deg", std::to_string(geometry::radToDeg(worst_rad)));
  EXPECT_LT(worst_m, 0.002);
  EXPECT_LT(worst_rad, geometry::degToRad(0.5));
}

TEST_F(BoardDetectionTest, BoardOutOfViewIsNotFound) {
  // Looking straight down at the table 0.3 m beside the board.
  Pose T_W_C = Pose::Identity();
  T_W_C.linear() = Vec3(1.0, -1.0, -1.0).asDiagonal();
  T_W_C.translation() = Vec3(0.6, 0.45, 0.45);
  auto obs = detectBoard(board_->render(T_W_C, K_, 3), K_, spec_);
  ASSERT_FALSE(obs.has_value());
  EXPECT_EQ(obs.error().code, ErrorCode::kNotFound);
  EXPECT_NE(obs.error().message.find("the board is not in view: 0 markers, 0 corners; at least 6 "
                                     "corners are needed"),
            std::string::npos)
      << obs.error().message;
}

TEST_F(BoardDetectionTest, BoardMostlyOutOfViewIsNotFound) {
  // Only a strip of the board's edge at the image's border.
  Pose T_T_C = Pose::Identity();
  T_T_C.translation() = Vec3(-0.19, 0.14, -0.45);
  auto obs = detectBoard(board_->render(T_W_T_ * T_T_C, K_, 4), K_, spec_);
  ASSERT_FALSE(obs.has_value());
  EXPECT_EQ(obs.error().code, ErrorCode::kNotFound);
  // Its first column of markers is decoded, but no chessboard corner is in the image.
  EXPECT_NE(obs.error().message.find("the board is not in view: 3 markers, 0 corners"),
            std::string::npos)
      << obs.error().message;
}

TEST_F(BoardDetectionTest, WrongImageSizeIsInvalid) {
  hw::RgbdFrame frame;
  frame.intrinsics = K_;
  frame.rgb.assign(100, 0);
  auto obs = detectBoard(frame, K_, spec_);
  ASSERT_FALSE(obs.has_value());
  EXPECT_EQ(obs.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(obs.error().message.find("has 100 bytes"), std::string::npos) << obs.error().message;

  hw::CameraIntrinsics other = K_;
  other.width_px = 1280;
  other.height_px = 720;
  auto mismatch = detectBoard(frame, other, spec_);
  ASSERT_FALSE(mismatch.has_value());
  EXPECT_NE(mismatch.error().message.find("the frame is 640 x 480 px"), std::string::npos);
}

TEST_F(BoardDetectionTest, InvalidSpecIsReported) {
  CharucoBoardSpec bad = spec_;
  bad.marker_m = 0.05;
  hw::RgbdFrame frame;
  frame.intrinsics = K_;
  auto obs = detectBoard(frame, K_, bad);
  ASSERT_FALSE(obs.has_value());
  EXPECT_NE(obs.error().message.find("must be smaller than square_m"), std::string::npos);
}

}  // namespace
}  // namespace rfgrasp::calibration
