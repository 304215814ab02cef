#include "plugins/grasp_rf_dqn/dqn_core/gripper_clearance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <utility>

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

// The angle coded in three bits (0: none; 1 + 2 i + s: the i-th of leans_rad, s = 1 negated).
double angleOfCode(int code, const std::vector<double>& leans_rad) {
  if (code == 0) return 0.0;
  const std::size_t i = static_cast<std::size_t>((code - 1) / 2);
  if (i >= leans_rad.size()) return 0.0;
  return (code - 1) % 2 == 0 ? leans_rad[i] : -leans_rad[i];
}

int codeOf(int lean_index, bool negative) { return 1 + 2 * lean_index + (negative ? 1 : 0); }

}  // namespace

double leanOf(std::uint8_t bits, const std::vector<double>& leans_rad) {
  return angleOfCode((bits >> 2) & 7, leans_rad);
}

std::uint8_t withLean(std::uint8_t camera_bits, int lean_index, bool negative) {
  return static_cast<std::uint8_t>(camera_bits | (codeOf(lean_index, negative) << 2));
}

double pitchOf(std::uint8_t bits, const std::vector<double>& leans_rad) {
  return angleOfCode((bits >> 5) & 7, leans_rad);
}

std::uint8_t withPitch(std::uint8_t camera_bits, int lean_index, bool negative) {
  return static_cast<std::uint8_t>(camera_bits | (codeOf(lean_index, negative) << 5));
}

namespace {

// Odd kernel side in pixels covering `m`.
int side(double m, double res) { return 2 * static_cast<int>(std::ceil(0.5 * m / res)) + 1; }

// One part of the gripper leaning by `lean` at the tcp, about u (the closing direction) or about
// the axis across it: its cross-section in the plane of the lean (x from centre - half to
// centre + half along that plane's level axis, h from h0 to h1 above the tcp) turned so that its
// top moves toward +x for a positive lean. Per cell offset along x (2 mm cells, 0 under the
// tcp), the part's lowest point above the tcp over that offset.
struct LeaningPart {
  int first = 0;
  std::vector<double> lowest_m;
};

LeaningPart leaningPart(double centre, double half, double h0, double h1, double lean, double res) {
  const double c = std::cos(lean), s = std::sin(lean);
  std::vector<std::pair<int, double>> samples;
  // The outline is enough: a rectangle's lowest point over any line across it lies on it.
  const double step = 0.25 * res;
  const auto add = [&](double x, double h) {
    const double X = x * c + h * s, H = -x * s + h * c;
    samples.emplace_back(static_cast<int>(std::lround(X / res)), H);
  };
  for (double x = centre - half; x <= centre + half + 1e-12; x += step) {
    add(x, h0);
    add(x, h1);
  }
  for (double h = h0; h <= h1 + 1e-12; h += step) {
    add(centre - half, h);
    add(centre + half, h);
  }
  LeaningPart p;
  int lo = samples.front().first, hi = lo;
  for (const auto& [r, h] : samples) {
    lo = std::min(lo, r);
    hi = std::max(hi, r);
  }
  p.first = lo;
  p.lowest_m.assign(static_cast<std::size_t>(hi - lo + 1), std::numeric_limits<double>::infinity());
  for (const auto& [r, h] : samples) {
    double& v = p.lowest_m[static_cast<std::size_t>(r - lo)];
    v = std::min(v, h);
  }
  return p;
}

// The parts of the gripper for one lean about u (offsets across u): fingers, body and camera.
struct LeaningGripper {
  LeaningPart fingers, body, camera;
};

// The parts for one pitch across u (offsets along u): each finger and each side's camera apart,
// as they stand at different distances along u.
struct PitchedGripper {
  LeaningPart finger_plus, finger_minus, body, camera_plus, camera_minus;
};

}  // namespace

std::vector<std::uint8_t> clearGrasps(const vision::Heightmaps& crop,
                                      const std::vector<std::uint8_t>& mask, double depth_m,
                                      double min_z_m, double clearance_m, double min_grip_width_m,
                                      const std::vector<double>& leans_rad,
                                      const GripperFootprint& g) {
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
  // Leaning: each part over the cells of its extent along u (a 1-row max filter), row by row
  // across u.
  const cv::Mat k_finger_u =
      cv::getStructuringElement(cv::MORPH_RECT, {side(g.finger_thickness_m + m2, res), 1});
  const cv::Mat k_body_u =
      cv::getStructuringElement(cv::MORPH_RECT, {side(g.body_along_m + m2, res), 1});
  const cv::Mat k_camera_u =
      cv::getStructuringElement(cv::MORPH_RECT, {side(g.camera_along_m + m2, res), 1});
  // Pitching: each part over the cells of its extent across u (a 1-column max filter), column
  // by column along u.
  const cv::Mat k_finger_v =
      cv::getStructuringElement(cv::MORPH_RECT, {1, side(g.finger_width_m + m2, res)});
  const cv::Mat k_body_v =
      cv::getStructuringElement(cv::MORPH_RECT, {1, side(g.body_across_m + m2, res)});
  const cv::Mat k_camera_v =
      cv::getStructuringElement(cv::MORPH_RECT, {1, side(g.camera_across_m + m2, res)});
  std::vector<LeaningGripper> leaning;  // [2 i + s]: the i-th lean, s = 1 its negative
  std::vector<PitchedGripper> pitched;  // the same for pitches
  const double margin = g.lateral_margin_m;
  const double finger_off_m = 0.5 * g.open_width_m + 0.5 * g.finger_thickness_m;
  const double body_top = g.body_above_tcp_m + g.body_height_m;
  const double camera_top = g.camera_above_tcp_m + g.camera_height_m;
  for (const double lean : leans_rad) {
    for (const double l : {lean, -lean}) {
      leaning.push_back(
          {leaningPart(0.0, 0.5 * g.finger_width_m + margin, 0.0, g.body_above_tcp_m, l, res),
           leaningPart(0.0, 0.5 * g.body_across_m + margin, g.body_above_tcp_m, body_top, l, res),
           leaningPart(0.0, 0.5 * g.camera_across_m + margin, g.camera_above_tcp_m, camera_top, l,
                       res)});
      const double finger_half = 0.5 * g.finger_thickness_m + margin;
      const double camera_half = 0.5 * g.camera_along_m + margin;
      pitched.push_back(
          {leaningPart(finger_off_m, finger_half, 0.0, g.body_above_tcp_m, l, res),
           leaningPart(-finger_off_m, finger_half, 0.0, g.body_above_tcp_m, l, res),
           leaningPart(0.0, 0.5 * g.body_along_m + margin, g.body_above_tcp_m, body_top, l, res),
           leaningPart(g.camera_offset_m, camera_half, g.camera_above_tcp_m, camera_top, l, res),
           leaningPart(-g.camera_offset_m, camera_half, g.camera_above_tcp_m, camera_top, l, res)});
    }
  }
  cv::Mat rotated, rotated_known, finger_max, body_max, camera_max;
  cv::Mat finger_u, body_u, camera_u, finger_v, body_v, camera_v;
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
    if (!leaning.empty()) {
      cv::dilate(rotated, finger_u, k_finger_u);
      cv::dilate(rotated, body_u, k_body_u);
      cv::dilate(rotated, camera_u, k_camera_u);
      cv::dilate(rotated, finger_v, k_finger_v);
      cv::dilate(rotated, body_v, k_body_v);
      cv::dilate(rotated, camera_v, k_camera_v);
    }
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
        std::uint8_t upright = 0;
        if (fingers && body) {
          if (at(camera_max, qx + camera_off, qy) <= camera_limit) upright |= kClearCameraPlus;
          if (at(camera_max, qx - camera_off, qy) <= camera_limit) upright |= kClearCameraMinus;
        }
        if (upright == 0 && leaning.empty()) continue;
        // Per line along the closing direction (+x of the rotated image), across the fingers'
        // width: the extent of what rises above the fingertips, as observed, from the outermost
        // such pixel on one side to that on the other. The widest line counts (a wall crossed
        // at a slant is no wider on any one line than its thickness / sin).
        bool grips = true;
        if (min_grip_px > 0) {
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
        if (!grips) continue;
        std::uint8_t bits = upright;
        // Straight down hits something: the leans in the order given, each both ways. A part
        // clears where, on every row across u under it, the cells of its extent along u stay
        // below its lowest point on that row (the fingers, as straight down, by the clearance
        // above it: their tips stand in what they close on).
        const auto part_clears = [&](const cv::Mat& mx, const LeaningPart& p, double u_off,
                                     double allowance) {
          for (std::size_t j = 0; j < p.lowest_m.size(); ++j) {
            const double y = qy + p.first + static_cast<int>(j);
            if (at(mx, qx + u_off, y) > zi + p.lowest_m[j] + allowance) return false;
          }
          return true;
        };
        // The same for a pitched part, column by column along u.
        const auto pitched_clears = [&](const cv::Mat& mx, const LeaningPart& p, double allowance) {
          for (std::size_t j = 0; j < p.lowest_m.size(); ++j) {
            const double x = qx + p.first + static_cast<int>(j);
            if (at(mx, x, qy) > zi + p.lowest_m[j] + allowance) return false;
          }
          return true;
        };
        for (std::size_t li = 0; bits == 0 && li < leaning.size(); ++li) {
          const LeaningGripper& lg = leaning[li];
          if (!part_clears(finger_u, lg.fingers, finger_off, clearance_m) ||
              !part_clears(finger_u, lg.fingers, -finger_off, clearance_m) ||
              !part_clears(body_u, lg.body, 0.0, -clearance_m)) {
            continue;
          }
          std::uint8_t cam = 0;
          if (part_clears(camera_u, lg.camera, camera_off, -clearance_m)) cam |= kClearCameraPlus;
          if (part_clears(camera_u, lg.camera, -camera_off, -clearance_m)) cam |= kClearCameraMinus;
          if (cam != 0) bits = withLean(cam, static_cast<int>(li / 2), li % 2 == 1);
        }
        for (std::size_t li = 0; bits == 0 && li < pitched.size(); ++li) {
          const PitchedGripper& pg = pitched[li];
          if (!pitched_clears(finger_v, pg.finger_plus, clearance_m) ||
              !pitched_clears(finger_v, pg.finger_minus, clearance_m) ||
              !pitched_clears(body_v, pg.body, -clearance_m)) {
            continue;
          }
          std::uint8_t cam = 0;
          if (pitched_clears(camera_v, pg.camera_plus, -clearance_m)) cam |= kClearCameraPlus;
          if (pitched_clears(camera_v, pg.camera_minus, -clearance_m)) cam |= kClearCameraMinus;
          if (cam != 0) bits = withPitch(cam, static_cast<int>(li / 2), li % 2 == 1);
        }
        out[(static_cast<std::size_t>(k) * H + r) * W + c] = bits;
      }
    }
  }
  return out;
}

}  // namespace rfgrasp::dqn
