#pragma once
// Finding the ChArUco board in a colour image and measuring its pose in the camera frame.

#include <cstdint>
#include <span>

#include "core/calibration/charuco_board.hpp"
#include "core/common/error.hpp"
#include "core/geometry/pose.hpp"
#include "core/hw/types.hpp"

namespace rfgrasp::calibration {

/// The board as one image saw it.
struct BoardObservation {
  geometry::Pose T_C_T = geometry::Pose::Identity();  ///< board frame T in the optical frame C
  int markers = 0;                                    ///< ArUco markers decoded
  int corners = 0;                                    ///< chessboard corners the pose uses
  double reprojection_rms_px = 0.0;                   ///< rms corner residual of the pose
};

/// Fewest chessboard corners a pose is computed from; fewer fail with kNotFound.
constexpr int kMinBoardCorners = 6;

/// Detects the board in an RGB image (row-major R G B, K.width_px * K.height_px * 3 bytes) and
/// estimates T_C_T from its chessboard corners. The image is taken as undistorted (the D415's
/// colour stream is rectified), so K alone models the camera.
/// Errors: kInvalidArgument for an invalid spec or an image of the wrong size; kNotFound when
/// fewer than kMinBoardCorners corners are found or they lie on one line (the message gives the
/// counts and what to change).
Expected<BoardObservation> detectBoard(std::span<const std::uint8_t> rgb,
                                       const hw::CameraIntrinsics& K, const CharucoBoardSpec& spec);

/// Same on a frame's colour image; K may differ from frame.intrinsics (a calibrated camera) but
/// must have the frame's size.
Expected<BoardObservation> detectBoard(const hw::RgbdFrame& frame, const hw::CameraIntrinsics& K,
                                       const CharucoBoardSpec& spec);

}  // namespace rfgrasp::calibration
