#include "plugins/dqn_core/gripper_clearance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <utility>

#include "plugins/dqn_core/q_network.hpp"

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

// A float image's value at the pixel nearest (x, y) (column, row); 0 beyond it: the table.
float heightAt(const cv::Mat& m, double x, double y) {
  const int xi = static_cast<int>(std::lround(x)), yi = static_cast<int>(std::lround(y));
  if (xi < 0 || yi < 0 || xi >= m.cols || yi >= m.rows) return 0.0f;
  return m.at<float>(yi, xi);
}

// One part of the gripper leaning by `lean` at the tcp, about u (the closing direction) or about
// the axis across it: its cross-section in the plane of the lean (x from centre - half to
// centre + half along that plane's level axis, h from h0 to h1 above the tcp) turned so that its
// top moves toward +x for a positive lean. Per cell offset along x (2 mm cells, 0 under the
// tcp), the part's lowest point above the tcp over that offset.
struct LeaningPart {
  int first = 0;
  std::vector<double> lowest_m;
  std::vector<int> order;  // offsets by lowest_m, lowest first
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
  p.order.resize(p.lowest_m.size());
  for (std::size_t j = 0; j < p.order.size(); ++j) p.order[j] = static_cast<int>(j);
  std::stable_sort(p.order.begin(), p.order.end(),
                   [&](int a, int b) { return p.lowest_m[a] < p.lowest_m[b]; });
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

// The gripper's parts for every lean and pitch, and the 1-row and 1-column max filters they are
// checked over, for a crop rotated so that the closing direction runs along +col.
struct LeaningCheck {
  const GripperFootprint g;
  const double res, clearance_m;
  std::vector<LeaningGripper> leaning;  // [2 i + s]: the i-th lean, s = 1 its negative
  std::vector<PitchedGripper> pitched;  // the same for pitches
  cv::Mat k_finger_u, k_body_u, k_camera_u, k_finger_v, k_body_v, k_camera_v;
  double finger_off, camera_off;  // px along u

  LeaningCheck(const GripperFootprint& gripper, double resolution_m, double clearance,
               const std::vector<double>& leans_rad)
      : g(gripper), res(resolution_m), clearance_m(clearance) {
    const double m = g.lateral_margin_m, m2 = 2.0 * m;
    // Leaning: each part over the cells of its extent along u (a 1-row max filter), row by
    // row across u; pitching: over those of its extent across u, column by column along u.
    const auto rect = [](cv::Point size) {
      return cv::getStructuringElement(cv::MORPH_RECT, size);
    };
    k_finger_u = rect({side(g.finger_thickness_m + m2, res), 1});
    k_body_u = rect({side(g.body_along_m + m2, res), 1});
    k_camera_u = rect({side(g.camera_along_m + m2, res), 1});
    k_finger_v = rect({1, side(g.finger_width_m + m2, res)});
    k_body_v = rect({1, side(g.body_across_m + m2, res)});
    k_camera_v = rect({1, side(g.camera_across_m + m2, res)});
    const double finger_off_m = 0.5 * g.open_width_m + 0.5 * g.finger_thickness_m;
    finger_off = finger_off_m / res;
    camera_off = g.camera_offset_m / res;
    // Each part swept up its own axis by the approach: the same cross-section, that much taller.
    const double up = g.lean_approach_m;
    const double finger_top = g.body_above_tcp_m + up;
    const double body_top = g.body_above_tcp_m + g.body_height_m + up;
    const double camera_top = g.camera_above_tcp_m + g.camera_height_m + up;
    const double finger_half = 0.5 * g.finger_thickness_m + m;
    const double camera_half = 0.5 * g.camera_along_m + m;
    for (const double lean : leans_rad) {
      for (const double l : {lean, -lean}) {
        leaning.push_back(
            {leaningPart(0.0, 0.5 * g.finger_width_m + m, 0.0, finger_top, l, res),
             leaningPart(0.0, 0.5 * g.body_across_m + m, g.body_above_tcp_m, body_top, l, res),
             leaningPart(0.0, 0.5 * g.camera_across_m + m, g.camera_above_tcp_m, camera_top, l,
                         res)});
        pitched.push_back(
            {leaningPart(finger_off_m, finger_half, 0.0, finger_top, l, res),
             leaningPart(-finger_off_m, finger_half, 0.0, finger_top, l, res),
             leaningPart(0.0, 0.5 * g.body_along_m + m, g.body_above_tcp_m, body_top, l, res),
             leaningPart(g.camera_offset_m, camera_half, g.camera_above_tcp_m, camera_top, l, res),
             leaningPart(-g.camera_offset_m, camera_half, g.camera_above_tcp_m, camera_top, l,
                         res)});
      }
    }
  }

  [[nodiscard]] bool empty() const { return leaning.empty(); }

  // The filtered images of one rotated crop.
  struct Images {
    cv::Mat finger_u, body_u, camera_u, finger_v, body_v, camera_v;
    double top = 0.0;  // the highest cell: a part's rest above it clears
  };
  [[nodiscard]] Images filter(const cv::Mat& rotated) const {
    Images im;
    cv::dilate(rotated, im.finger_u, k_finger_u);
    cv::dilate(rotated, im.body_u, k_body_u);
    cv::dilate(rotated, im.camera_u, k_camera_u);
    cv::dilate(rotated, im.finger_v, k_finger_v);
    cv::dilate(rotated, im.body_v, k_body_v);
    cv::dilate(rotated, im.camera_v, k_camera_v);
    cv::minMaxLoc(rotated, nullptr, &im.top);
    return im;
  }

  // The leans in which the grasp with its tcp at (qx, qy) of the rotated crop, zi above the
  // table, clears: tilts in order, then pitches, each as clearGrasps' bits; only the first
  // unless `all`. A part clears where, on every line across the lean's axis under it, the
  // cells of its extent along that axis stay below its lowest point on that line (the fingers,
  // as straight down, by the clearance above it: their tips stand in what they close on).
  std::vector<std::uint8_t> leans(const Images& im, double qx, double qy, double zi,
                                  bool all) const {
    const auto at = heightAt;
    // The part's lowest points first: once a point stands above the highest cell, so do the
    // rest (most of a part swept up its approach does).
    const auto leaning_clears = [&](const cv::Mat& mx, const LeaningPart& p, double u_off,
                                    double allowance) {
      for (const int j : p.order) {
        const double z = zi + p.lowest_m[j] + allowance;
        if (z >= im.top) return true;
        if (at(mx, qx + u_off, qy + p.first + j) > z) return false;
      }
      return true;
    };
    const auto pitched_clears = [&](const cv::Mat& mx, const LeaningPart& p, double allowance) {
      for (const int j : p.order) {
        const double z = zi + p.lowest_m[j] + allowance;
        if (z >= im.top) return true;
        if (at(mx, qx + p.first + j, qy) > z) return false;
      }
      return true;
    };
    std::vector<std::uint8_t> out;
    for (std::size_t li = 0; li < leaning.size() && (all || out.empty()); ++li) {
      const LeaningGripper& lg = leaning[li];
      if (!leaning_clears(im.finger_u, lg.fingers, finger_off, clearance_m) ||
          !leaning_clears(im.finger_u, lg.fingers, -finger_off, clearance_m) ||
          !leaning_clears(im.body_u, lg.body, 0.0, -clearance_m)) {
        continue;
      }
      std::uint8_t cam = 0;
      if (leaning_clears(im.camera_u, lg.camera, camera_off, -clearance_m)) cam |= kClearCameraPlus;
      if (leaning_clears(im.camera_u, lg.camera, -camera_off, -clearance_m)) {
        cam |= kClearCameraMinus;
      }
      if (cam != 0) out.push_back(withLean(cam, static_cast<int>(li / 2), li % 2 == 1));
    }
    for (std::size_t li = 0; li < pitched.size() && (all || out.empty()); ++li) {
      const PitchedGripper& pg = pitched[li];
      if (!pitched_clears(im.finger_v, pg.finger_plus, clearance_m) ||
          !pitched_clears(im.finger_v, pg.finger_minus, clearance_m) ||
          !pitched_clears(im.body_v, pg.body, -clearance_m)) {
        continue;
      }
      std::uint8_t cam = 0;
      if (pitched_clears(im.camera_v, pg.camera_plus, -clearance_m)) cam |= kClearCameraPlus;
      if (pitched_clears(im.camera_v, pg.camera_minus, -clearance_m)) cam |= kClearCameraMinus;
      if (cam != 0) out.push_back(withPitch(cam, static_cast<int>(li / 2), li % 2 == 1));
    }
    return out;
  }
};

namespace {

// The crop's heights rotated by rotation k about its centre (nearest cell), so that the
// closing direction runs along +col; and the pixel (r, c) there.
struct Rotation {
  cv::Matx23d M;
  double ca, sa, cx, cy;
  Rotation(int k, int W, int H)
      : ca(std::cos(rotationAngle(k))),
        sa(std::sin(rotationAngle(k))),
        cx(0.5 * (W - 1)),
        cy(0.5 * (H - 1)) {
    // Destination pixel q samples the source at centre + R(a) (q - centre).
    M = cv::Matx23d(ca, -sa, cx - ca * cx + sa * cy, sa, ca, cy - sa * cx - ca * cy);
  }
  void warp(const cv::Mat& src, cv::Mat& dst) const {
    cv::warpAffine(src, dst, M, src.size(), cv::INTER_NEAREST | cv::WARP_INVERSE_MAP,
                   cv::BORDER_CONSTANT, cv::Scalar(0));
  }
  // The pixel in the rotated image: R(a)^T (p - centre) + centre.
  [[nodiscard]] std::pair<double, double> of(int r, int c) const {
    const double dx = c - cx, dy = r - cy;
    return {ca * dx + sa * dy + cx, -sa * dx + ca * dy + cy};
  }
};

}  // namespace

struct LeaningClearance::Impl {
  const vision::Heightmaps& crop;
  double depth_m, min_z_m;
  LeaningCheck check;
  std::vector<std::optional<LeaningCheck::Images>> images;  // per rotation, made when asked
};

LeaningClearance::LeaningClearance(const vision::Heightmaps& crop, double depth_m, double min_z_m,
                                   double clearance_m, const std::vector<double>& leans_rad,
                                   const GripperFootprint& gripper)
    : impl_(std::make_unique<Impl>(Impl{
          crop, depth_m, min_z_m, LeaningCheck(gripper, crop.resolution_m, clearance_m, leans_rad),
          std::vector<std::optional<LeaningCheck::Images>>(kRotations)})) {}

LeaningClearance::~LeaningClearance() = default;

std::vector<std::uint8_t> LeaningClearance::leans(int rotation, int row, int col) {
  Impl& m = *impl_;
  const int H = m.crop.height_px, W = m.crop.width_px;
  if (m.check.empty() || rotation < 0 || rotation >= kRotations || row < 0 || col < 0 || row >= H ||
      col >= W) {
    return {};
  }
  const Rotation rot(rotation, W, H);
  auto& im = m.images[static_cast<std::size_t>(rotation)];
  if (!im) {
    const cv::Mat height(H, W, CV_32F, const_cast<float*>(m.crop.height_m.data()));
    cv::Mat rotated;
    rot.warp(height, rotated);
    im = m.check.filter(rotated);
  }
  const auto [qx, qy] = rot.of(row, col);
  return m.check.leans(*im, qx, qy, graspHeight(m.crop, row, col, m.depth_m, m.min_z_m), true);
}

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
      if (mask[crop.index(r, c)])
        z[crop.index(r, c)] = static_cast<float>(graspHeight(crop, r, c, depth_m, min_z_m));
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
  const LeaningCheck leaning(g, res, clearance_m, leans_rad);
  const double finger_off = leaning.finger_off, camera_off = leaning.camera_off;  // px along u
  cv::Mat rotated, rotated_known, finger_max, body_max, camera_max;
  LeaningCheck::Images leaning_images;
  for (int k = 0; k < kRotations; ++k) {
    const Rotation rot(k, W, H);
    rot.warp(height, rotated);
    if (min_grip_width_m > 0.0) rot.warp(known_src, rotated_known);
    cv::dilate(rotated, finger_max, k_finger);
    cv::dilate(rotated, body_max, k_body);
    cv::dilate(rotated, camera_max, k_camera);
    if (!leaning.empty()) leaning_images = leaning.filter(rotated);
    const auto at = heightAt;
    for (int r = 0; r < H; ++r) {
      for (int c = 0; c < W; ++c) {
        const std::size_t i = crop.index(r, c);
        if (!mask[i]) continue;
        const auto [qx, qy] = rot.of(r, c);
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
        // Straight down hits something: the leans in the order given, each both ways, then the
        // pitches.
        if (bits == 0) {
          const auto first = leaning.leans(leaning_images, qx, qy, zi, false);
          if (!first.empty()) bits = first.front();
        }
        out[(static_cast<std::size_t>(k) * H + r) * W + c] = bits;
      }
    }
  }
  return out;
}

}  // namespace rfgrasp::dqn
