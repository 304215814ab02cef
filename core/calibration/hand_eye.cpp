#include "core/calibration/hand_eye.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <string>

namespace rfgrasp::calibration {
namespace {

using geometry::Mat3;
using geometry::Pose;
using geometry::Vec3;

bool isRigid(const Pose& T) {
  const Mat3 R = T.linear();
  return T.matrix().allFinite() && (R.transpose() * R - Mat3::Identity()).norm() < 1e-6 &&
         R.determinant() > 0.0;
}

// The rotation nearest (Frobenius) to the sum of rotations: the chordal mean.
Mat3 chordalMean(const std::vector<Mat3>& rotations) {
  Mat3 sum = Mat3::Zero();
  for (const Mat3& R : rotations) sum += R;
  Eigen::JacobiSVD<Mat3> svd(sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() > 0.0 ? 1.0 : -1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

// Empty when some two flange motions turn by min_rotation about axes at least min_rotation
// apart; else why not. Flange motions between views, expressed in the flange frame, have the
// same angles and (rotated by the unknown R_F_C) the same axes as the camera's.
std::string motionProblem(std::span<const HandEyeSample> samples, double min_rotation_rad) {
  std::vector<Vec3> axes;
  double largest_rad = 0.0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    for (std::size_t j = i + 1; j < samples.size(); ++j) {
      const Eigen::AngleAxisd motion(samples[i].T_B_F.linear().transpose() *
                                     samples[j].T_B_F.linear());
      largest_rad = std::max(largest_rad, motion.angle());
      if (motion.angle() >= min_rotation_rad) axes.push_back(motion.axis());
    }
  }
  const double min_sin = std::sin(min_rotation_rad);
  for (std::size_t a = 0; a < axes.size(); ++a) {
    for (std::size_t b = a + 1; b < axes.size(); ++b) {
      if (axes[a].cross(axes[b]).norm() >= min_sin) return {};
    }
  }
  const std::string largest =
      std::to_string(static_cast<int>(std::lround(geometry::radToDeg(largest_rad))));
  return axes.empty() ? "the largest rotation between two of them is " + largest + " degrees"
                      : "every rotation between them is about one axis";
}

cv::HandEyeCalibrationMethod toCv(HandEyeMethod method) {
  switch (method) {
    case HandEyeMethod::kTsai:
      return cv::CALIB_HAND_EYE_TSAI;
    case HandEyeMethod::kPark:
      return cv::CALIB_HAND_EYE_PARK;
    case HandEyeMethod::kHoraud:
      return cv::CALIB_HAND_EYE_HORAUD;
    case HandEyeMethod::kAndreff:
      return cv::CALIB_HAND_EYE_ANDREFF;
    case HandEyeMethod::kDaniilidis:
      return cv::CALIB_HAND_EYE_DANIILIDIS;
  }
  return cv::CALIB_HAND_EYE_PARK;
}

cv::Mat toCvMat(const Mat3& R) {
  cv::Mat m(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m.at<double>(r, c) = R(r, c);
  }
  return m;
}

cv::Mat toCvMat(const Vec3& t) { return (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z()); }

}  // namespace

HandEyeResult handEyeResidual(std::span<const HandEyeSample> samples, const Pose& T_F_C) {
  RFGRASP_CHECK(!samples.empty(), "handEyeResidual needs samples");
  std::vector<Pose> boards;
  std::vector<Mat3> rotations;
  Vec3 mean_p = Vec3::Zero();
  for (const HandEyeSample& s : samples) {
    boards.push_back(s.T_B_F * T_F_C * s.T_C_T);
    rotations.push_back(boards.back().linear());
    mean_p += boards.back().translation();
  }
  const double n = static_cast<double>(samples.size());
  HandEyeResult result;
  result.T_F_C = T_F_C;
  result.T_B_T.linear() = chordalMean(rotations);
  result.T_B_T.translation() = mean_p / n;
  double sum_sq_m = 0.0, sum_sq_rad = 0.0;
  for (const Pose& T_B_T : boards) {
    const geometry::PoseError e = geometry::poseError(T_B_T, result.T_B_T);
    result.sample_error_m.push_back(e.translation_m);
    result.sample_error_rad.push_back(e.rotation_rad);
    sum_sq_m += e.translation_m * e.translation_m;
    sum_sq_rad += e.rotation_rad * e.rotation_rad;
  }
  result.residual_m = std::sqrt(sum_sq_m / n);
  result.residual_rad = std::sqrt(sum_sq_rad / n);
  return result;
}

Expected<HandEyeResult> solveHandEye(std::span<const HandEyeSample> samples,
                                     const HandEyeOptions& options) {
  if (samples.size() < 3) {
    return fail(ErrorCode::kInvalidArgument,
                "hand-eye calibration needs at least 3 views of the board (got " +
                    std::to_string(samples.size()) +
                    "); take 10-15 from poses that tilt the wrist about two axes");
  }
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!isRigid(samples[i].T_B_F) || !isRigid(samples[i].T_C_T)) {
      return fail(ErrorCode::kInvalidArgument,
                  "sample " + std::to_string(i) +
                      ": a pose is not a rigid transform (its rotation is not orthonormal "
                      "or it has non-finite values)");
    }
  }
  if (const std::string why = motionProblem(samples, options.min_rotation_rad); !why.empty()) {
    const auto min_deg = std::lround(geometry::radToDeg(options.min_rotation_rad));
    return fail(ErrorCode::kInvalidArgument,
                "the " + std::to_string(samples.size()) +
                    " views do not determine the camera "
                    "mount: " +
                    why +
                    ". The poses must rotate the wrist about at least two "
                    "different axes by at least ~" +
                    std::to_string(min_deg) +
                    " degrees (tilt the camera about the board's x and y axes)");
  }

  std::vector<cv::Mat> R_B_F, t_B_F, R_C_T, t_C_T;
  for (const HandEyeSample& s : samples) {
    R_B_F.push_back(toCvMat(Mat3(s.T_B_F.linear())));
    t_B_F.push_back(toCvMat(Vec3(s.T_B_F.translation())));
    R_C_T.push_back(toCvMat(Mat3(s.T_C_T.linear())));
    t_C_T.push_back(toCvMat(Vec3(s.T_C_T.translation())));
  }
  cv::Mat R_F_C, t_F_C;
  try {
    // OpenCV's names: gripper = flange F, base = B, target = board T, cam = C.
    cv::calibrateHandEye(R_B_F, t_B_F, R_C_T, t_C_T, R_F_C, t_F_C, toCv(options.method));
  } catch (const cv::Exception& e) {
    // Seen with Andreff's linear solver on noisy views ("determinant(R) is null").
    return fail(ErrorCode::kInternal, std::string("the hand-eye solver failed on these views (") +
                                          e.what() + "); use HandEyeMethod::kPark");
  }

  Mat3 R;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = R_F_C.at<double>(r, c);
  }
  Pose T_F_C = Pose::Identity();
  T_F_C.linear() = chordalMean({R});  // some solvers return a slightly non-orthonormal matrix
  T_F_C.translation() = Vec3(t_F_C.at<double>(0), t_F_C.at<double>(1), t_F_C.at<double>(2));
  if (!T_F_C.matrix().allFinite()) {
    return fail(ErrorCode::kInternal, "the hand-eye solver returned no finite solution");
  }
  return handEyeResidual(samples, T_F_C);
}

}  // namespace rfgrasp::calibration
