#include "plugins/grasp_rf_dqn/dqn_core/gripper_clearance.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "plugins/grasp_rf_dqn/dqn_core/q_network.hpp"

namespace rfgrasp::dqn {

double graspHeight(const vision::Heightmaps& crop, int row, int col, double depth_m,
                   double min_z_m) {
  float top = 0.0f;
  for (int dr = -1; dr <= 1; ++dr) {
    for (int dc = -1; dc <= 1; ++dc) {
      const int r = std::clamp(row + dr, 0, crop.height_px - 1);
      const int c = std::clamp(col + dc, 0, crop.width_px - 1);
      top = std::max(top, crop.height_m[crop.index(r, c)]);
    }
  }
  return std::max(static_cast<double>(top) - depth_m, min_z_m);
}

namespace {

// Odd kernel side in pixels covering `m`.
int side(double m, double res) { return 2 * static_cast<int>(std::ceil(0.5 * m / res)) + 1; }

}  // namespace

std::vector<std::uint8_t> clearGrasps(const vision::Heightmaps& crop,
                                      const std::vector<std::uint8_t>& mask, double depth_m,
                                      double min_z_m, double clearance_m,
                                      double min_grip_width_m, const GripperFootprint& g) {
  const int H = crop.height_px, W = crop.width_px;
  const double res = crop.resolution_m;
  std::vector<std::uint8_t> out(static_cast<std::size_t>(kRotations) * H * W, 0);
  std::vector<float> z(static_cast<std::size_t>(H) * W, 0.0f);
  for (int r = 0; r < H; ++r) {
    for (int c = 0; c < W; ++c) {
      if (mask[crop.index(r, c)]) z[crop.index(r, c)] = static_cast<float>(graspHeight(crop, r, c, depth_m, min_z_m));
    }
  }
  const cv::Mat height(H, W, CV_32F, const_cast<float*>(crop.height_m.data()));
  // In an image rotated so that the closing direction runs along +col, each part's footprint is
  // an axis-aligned rectangle: a max filter of its size gives the highest point under it.
  const double m2 = 2.0 * g.lateral_margin_m;
  const cv::Mat k_finger = cv::getStructuringElement(
      cv::MORPH_RECT, {side(g.finger_thickness_m + m2, res), side(g.finger_width_m + m2, res)});
  const cv::Mat k_body = cv::getStructuringElement(
      cv::MORPH_RECT, {side(g.body_along_m + m2, res), side(g.body_across_m + m2, res)});
  const cv::Mat k_camera = cv::getStructuringElement(
      cv::MORPH_RECT, {side(g.camera_along_m + m2, res), side(g.camera_across_m + m2, res)});
  const double finger_off = (0.5 * g.open_width_m + 0.5 * g.finger_thickness_m) / res;
  const double camera_off = g.camera_offset_m / res;
  const double cx = 0.5 * (W - 1), cy = 0.5 * (H - 1);
  // Between the open fingers' inner faces, across the fingers' width: what they close on.
  const int span = static_cast<int>(std::floor(0.5 * g.open_width_m / res));
  const int half_width = static_cast<int>(std::floor(0.5 * g.finger_width_m / res));
  const int min_grip_px = static_cast<int>(std::ceil(min_grip_width_m / res - 1e-9));
  // Observed cells only count as something to grip: filled ones (behind a wall, in a shadow)
  // are guesses that ramp from the wall's top down to the floor.
  cv::Mat known_src;
  if (crop.known.size() == crop.height_m.size()) {
    known_src = cv::Mat(H, W, CV_8U, const_cast<std::uint8_t*>(crop.known.data()));
  } else {
    known_src = cv::Mat(H, W, CV_8U, cv::Scalar(1));
  }
  cv::Mat rotated, rotated_known, finger_max, body_max, camera_max;
  for (int k = 0; k < kRotations; ++k) {
    const double a = rotationAngle(k);
    const double ca = std::cos(a), sa = std::sin(a);
    // Destination pixel q samples the source at centre + R(a) (q - centre).
    const cv::Matx23d M(ca, -sa, cx - ca * cx + sa * cy, sa, ca, cy - sa * cx - ca * cy);
    cv::warpAffine(height, rotated, M, height.size(), cv::INTER_NEAREST | cv::WARP_INVERSE_MAP,
                   cv::BORDER_CONSTANT, cv::Scalar(0));
    if (min_grip_width_m > 0.0) {
      cv::warpAffine(known_src, rotated_known, M, height.size(),
                     cv::INTER_NEAREST | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT, cv::Scalar(0));
    }
    cv::dilate(rotated, finger_max, k_finger);
    cv::dilate(rotated, body_max, k_body);
    cv::dilate(rotated, camera_max, k_camera);
    const auto at = [&](const cv::Mat& m, double x, double y) {
      const int xi = static_cast<int>(std::lround(x)), yi = static_cast<int>(std::lround(y));
      if (xi < 0 || yi < 0 || xi >= W || yi >= H) return 0.0f;  // beyond the crop: the table
      return m.at<float>(yi, xi);
    };
    for (int r = 0; r < H; ++r) {
      for (int c = 0; c < W; ++c) {
        const std::size_t i = crop.index(r, c);
        if (!mask[i]) continue;
        // The pixel in the rotated image: R(a)^T (p - centre) + centre.
        const double dx = c - cx, dy = r - cy;
        const double qx = ca * dx + sa * dy + cx, qy = -sa * dx + ca * dy + cy;
        const double zi = z[i];
        const bool fingers = std::max(at(finger_max, qx + finger_off, qy),
                                      at(finger_max, qx - finger_off, qy)) <= zi + clearance_m;
        const bool body = at(body_max, qx, qy) <= zi + g.body_above_tcp_m - clearance_m;
        const double camera_limit = zi + g.camera_above_tcp_m - clearance_m;
        bool grips = true;
        if (fingers && body && min_grip_px > 0) {
          // Per line along the closing direction (+x of the rotated image), across the
          // fingers' width: the extent of what rises above the fingertips, as observed, from the
          // outermost such pixel on one side to that on the other. The widest line counts (a
          // wall crossed at a slant is no wider on any one line than its thickness / sin).
          const int x0 = static_cast<int>(std::lround(qx)), y0 = static_cast<int>(std::lround(qy));
          const float rise = static_cast<float>(zi + kGripRise_m);
          int widest = 0;
          for (int ky = -half_width; ky <= half_width && widest < min_grip_px; ++ky) {
            const int y = y0 + ky;
            if (y < 0 || y >= H) continue;
            const float* line = rotated.ptr<float>(y);
            const std::uint8_t* seen = rotated_known.ptr<std::uint8_t>(y);
            int lo = span + 1, hi = -span - 1;
            for (int kx = -span; kx <= span; ++kx) {
              const int x = x0 + kx;
              if (x < 0 || x >= W || line[x] <= rise || !seen[x]) continue;
              lo = std::min(lo, kx);
              hi = std::max(hi, kx);
            }
            widest = std::max(widest, hi - lo + 1);
          }
          grips = widest >= min_grip_px;
        }
        std::uint8_t bits = 0;
        if (fingers && body && grips) {
          if (at(camera_max, qx + camera_off, qy) <= camera_limit) bits |= kClearCameraPlus;
          if (at(camera_max, qx - camera_off, qy) <= camera_limit) bits |= kClearCameraMinus;
        }
        out[(static_cast<std::size_t>(k) * H + r) * W + c] = bits;
      }
    }
  }
  return out;
}

}  // namespace rfgrasp::dqn
