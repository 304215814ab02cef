#pragma once
// Eye-in-hand calibration: the wrist camera's pose on the flange, T_F_C, from views of a board
// that stays fixed in the arm's base frame while the arm moves (AX = XB).

#include <span>
#include <vector>

#include "core/common/error.hpp"
#include "core/geometry/pose.hpp"

namespace rfgrasp::calibration {

/// One view: where the flange was and where the camera saw the board.
struct HandEyeSample {
  geometry::Pose T_B_F = geometry::Pose::Identity();  ///< flange in the base (forward kinematics)
  geometry::Pose T_C_T = geometry::Pose::Identity();  ///< board in the camera (detectBoard)
};

/// OpenCV's hand-eye solvers (cv::HandEyeCalibrationMethod).
enum class HandEyeMethod { kTsai, kPark, kHoraud, kAndreff, kDaniilidis };

struct HandEyeOptions {
  /// Park and Martin: the rotation as a least-squares fit on SO(3) over every pair of views,
  /// then the translation by linear least squares. On the rendered known-answer test
  /// (MethodsAgreeOnRenderedViews prints them) Tsai, Park, Horaud and Daniilidis agree to within
  /// 0.02 mm and 0.003 degrees, Park marginally best; OpenCV 4.6's Andreff fails there.
  HandEyeMethod method = HandEyeMethod::kPark;
  /// Motion that counts: two views must differ by at least this rotation, about at least two
  /// axes this far apart, or the solution is not determined.
  double min_rotation_rad = geometry::degToRad(10.0);
};

struct HandEyeResult {
  geometry::Pose T_F_C = geometry::Pose::Identity();  ///< camera optical frame on the flange
  /// The board in the base frame (the mean of T_B_F * T_F_C * T_C_T over the samples).
  geometry::Pose T_B_T = geometry::Pose::Identity();
  /// Rms spread of the samples' board position and orientation about that mean: how well the
  /// solution explains the views (a few mm / a few mrad for a good calibration).
  double residual_m = 0.0;
  double residual_rad = 0.0;
  /// Each sample's board position and orientation error against the mean, in sample order
  /// (large ones point at a bad view: a blurred frame, a stale joint state).
  std::vector<double> sample_error_m;
  std::vector<double> sample_error_rad;
};

/// Solves T_F_C from at least 3 samples. kInvalidArgument when there are too few samples, a
/// pose is not rigid, or the motion does not determine the solution (all rotations about one
/// axis, or too small); the message says how to choose the poses.
Expected<HandEyeResult> solveHandEye(std::span<const HandEyeSample> samples,
                                     const HandEyeOptions& options = {});

/// The board-in-base residual of a given T_F_C over the samples (what solveHandEye reports),
/// e.g. to compare a calibration with the URDF's nominal camera mount.
HandEyeResult handEyeResidual(std::span<const HandEyeSample> samples, const geometry::Pose& T_F_C);

}  // namespace rfgrasp::calibration
