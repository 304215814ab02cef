#include "core/calibration/board_detection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/calibration/opencv_board.hpp"

namespace rfgrasp::calibration {
namespace {

// Half the side of the cornerSubPix window: as large as the white margin between a corner and
// the nearest marker allows, so that the window sees the two black squares and nothing else.
int subPixHalfWindow(const std::vector<cv::Point2f>& corners, const std::vector<int>& ids,
                     const CharucoBoardSpec& spec) {
  const int row = spec.squares_x - 1;  // corners per board row; id = y * row + x
  double min_square_px = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < ids.size(); ++i) {
    for (std::size_t j = 0; j < ids.size(); ++j) {
      const bool right = ids[j] == ids[i] + 1 && ids[i] % row != row - 1;
      const bool below = ids[j] == ids[i] + row;
      if (right || below) {
        min_square_px =
            std::min(min_square_px, static_cast<double>(cv::norm(corners[j] - corners[i])));
      }
    }
  }
  if (!std::isfinite(min_square_px)) return 3;
  const double margin_px = min_square_px * (spec.square_m - spec.marker_m) / (2.0 * spec.square_m);
  return std::clamp(static_cast<int>(0.7 * margin_px), 2, 12);
}

std::string notInView(int markers, int corners) {
  return "the board is not in view: " + std::to_string(markers) + " markers, " +
         std::to_string(corners) + " corners; at least " + std::to_string(kMinBoardCorners) +
         " corners are needed. Move the camera so that the whole board is in the image, about "
         "0.3-0.8 m away and lit without glare, and check the board spec (dictionary, squares)";
}

// The detection proper, for a validated spec and image; OpenCV may throw from here.
Expected<BoardObservation> detectValidated(std::span<const std::uint8_t> rgb,
                                           const hw::CameraIntrinsics& K,
                                           const CharucoBoardSpec& spec) {
  // cv::Mat does not write through a const image; the cast only lets it wrap the bytes.
  const cv::Mat colour(K.height_px, K.width_px, CV_8UC3,
                       const_cast<std::uint8_t*>(rgb.data()));  // NOLINT
  cv::Mat gray;
  cv::cvtColor(colour, gray, cv::COLOR_RGB2GRAY);

  const cv::Ptr<cv::aruco::CharucoBoard> board = detail::makeCvBoard(spec);
  const cv::Matx33d camera(K.fx_px, 0.0, K.cx_px, 0.0, K.fy_px, K.cy_px, 0.0, 0.0, 1.0);
  const cv::Mat no_distortion = cv::Mat::zeros(1, 5, CV_64F);

  auto params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  std::vector<std::vector<cv::Point2f>> marker_corners;
  std::vector<int> marker_ids;
  cv::aruco::detectMarkers(gray, board->dictionary, marker_corners, marker_ids, params);
  const int markers = static_cast<int>(marker_ids.size());

  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
  if (markers > 0) {
    // With the camera matrix, OpenCV predicts the corners from the markers' pose (better than
    // local homographies under perspective).
    cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, gray, board, corners, ids,
                                         camera, no_distortion);
  }
  const int n = static_cast<int>(ids.size());
  if (n < kMinBoardCorners) return fail(ErrorCode::kNotFound, notInView(markers, n));
  if (cv::aruco::testCharucoCornersCollinear(board, ids)) {
    return fail(ErrorCode::kNotFound,
                "the board's " + std::to_string(n) +
                    " visible corners lie on one line, which fixes no pose; bring more of the "
                    "board into the image");
  }

  // OpenCV 4.6's interpolation leaves the corners biased by up to half a pixel (on a sharp
  // synthetic board it returns 200.0 for an edge at 199.5, where cornerSubPix alone finds
  // 199.5). A second cornerSubPix with a window sized to the board removes that: on the
  // rendered views of board_detection_test the pose errors drop from 0.45-0.71 mm to
  // 0.03-0.34 mm.
  const int w = subPixHalfWindow(corners, ids, spec);
  std::vector<cv::Point2f> refined = corners;
  cv::cornerSubPix(gray, refined, cv::Size(w, w), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-3));
  for (std::size_t i = 0; i < refined.size(); ++i) {
    // A corner that ran off (blur, glare) keeps OpenCV's estimate.
    if (cv::norm(refined[i] - corners[i]) > w) refined[i] = corners[i];
  }

  std::vector<cv::Point3f> object;
  object.reserve(ids.size());
  for (const int id : ids) object.push_back(board->chessboardCorners[static_cast<std::size_t>(id)]);
  cv::Mat rvec, tvec;
  // IPPE is the planar-target solver: exact for a plane, no initial guess; LM then polishes it.
  if (!cv::solvePnP(object, refined, camera, no_distortion, rvec, tvec, false, cv::SOLVEPNP_IPPE)) {
    return fail(ErrorCode::kNotFound, "no board pose fits the " + std::to_string(n) +
                                          " corners found; bring more of the board into view");
  }
  cv::solvePnPRefineLM(object, refined, camera, no_distortion, rvec, tvec);

  std::vector<cv::Point2f> projected;
  cv::projectPoints(object, rvec, tvec, camera, no_distortion, projected);
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < projected.size(); ++i) {
    const cv::Point2f d = projected[i] - refined[i];
    sum_sq += d.dot(d);
  }

  cv::Matx33d R;
  cv::Rodrigues(rvec, R);
  BoardObservation obs;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) obs.T_C_T.linear()(r, c) = R(r, c);
    obs.T_C_T.translation()(r) = tvec.at<double>(r);
  }
  obs.markers = markers;
  obs.corners = n;
  obs.reprojection_rms_px = std::sqrt(sum_sq / static_cast<double>(n));
  return obs;
}

}  // namespace

Expected<BoardObservation> detectBoard(std::span<const std::uint8_t> rgb,
                                       const hw::CameraIntrinsics& K,
                                       const CharucoBoardSpec& spec) {
  if (auto ok = validateBoardSpec(spec); !ok) return std::unexpected(ok.error());
  const std::size_t expected_bytes = static_cast<std::size_t>(std::max(K.width_px, 0)) *
                                     static_cast<std::size_t>(std::max(K.height_px, 0)) * 3;
  if (K.width_px <= 0 || K.height_px <= 0 || rgb.size() != expected_bytes) {
    return fail(ErrorCode::kInvalidArgument,
                "the colour image has " + std::to_string(rgb.size()) + " bytes but intrinsics of " +
                    std::to_string(K.width_px) + " x " + std::to_string(K.height_px) + " px need " +
                    std::to_string(expected_bytes) +
                    "; pass the intrinsics of the stream the image came from");
  }
  if (!(K.fx_px > 0.0 && K.fy_px > 0.0)) {
    return fail(ErrorCode::kInvalidArgument, "the intrinsics' focal lengths must be positive");
  }
  try {
    return detectValidated(rgb, K, spec);
  } catch (const cv::Exception& e) {
    return fail(ErrorCode::kInternal,
                std::string("board detection failed inside OpenCV: ") + e.what());
  }
}

Expected<BoardObservation> detectBoard(const hw::RgbdFrame& frame, const hw::CameraIntrinsics& K,
                                       const CharucoBoardSpec& spec) {
  if (frame.intrinsics.width_px != K.width_px || frame.intrinsics.height_px != K.height_px) {
    return fail(ErrorCode::kInvalidArgument,
                "the frame is " + std::to_string(frame.intrinsics.width_px) + " x " +
                    std::to_string(frame.intrinsics.height_px) + " px but the intrinsics are for " +
                    std::to_string(K.width_px) + " x " + std::to_string(K.height_px) +
                    "; use the intrinsics of the frame's stream");
  }
  return detectBoard(std::span<const std::uint8_t>(frame.rgb), K, spec);
}

}  // namespace rfgrasp::calibration
