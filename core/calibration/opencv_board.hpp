#pragma once
// Private to this folder's .cpp files: the OpenCV objects behind a CharucoBoardSpec. Public
// headers never include this (OpenCV stays out of the rest of the build).

#include <opencv2/aruco/charuco.hpp>

#include "core/calibration/charuco_board.hpp"

namespace rfgrasp::calibration::detail {

/// The OpenCV board for a spec that validateBoardSpec accepted.
cv::Ptr<cv::aruco::CharucoBoard> makeCvBoard(const CharucoBoardSpec& spec);

}  // namespace rfgrasp::calibration::detail
